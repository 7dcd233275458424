//! Trains a config on the synthetic test walks and prints fit and recognition figures:
//! `cargo run --release -p srnpb-core --example synthetic -- [paper|default] [epochs]`.

#[path = "../tests/common/mod.rs"]
mod common;

use srnpb_core::*;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let mut config = Config::named(args.get(1).map(String::as_str).unwrap_or("default"))?;
    if let Some(e) = args.get(2) {
        config.epochs = e.parse().expect("epochs must be a number");
    }
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    if let Some(v) = env("ETA_R") {
        config.eta_r = v;
    }
    if let Some(v) = env("WINDOW") {
        config.window = v as usize;
    }
    if let Some(v) = env("BURN_IN") {
        config.burn_in = v as usize;
    }
    if let Some(v) = env("CHUNK") {
        config.chunk = v as usize;
    }
    if let Some(v) = env("DAMPING") {
        config.damping = v;
    }
    if let Some(v) = env("ETA_PB") {
        config.eta_pb = v;
    }
    if let Some(v) = env("ETA_BP") {
        config.eta_bp = v;
    }
    if std::env::var("PAPER_RULE").is_ok() {
        config.recognition = RecognitionRule::Paper;
    }
    let data = common::three();
    for (l, s) in &data {
        println!("{l}: {} rows", s.len());
    }
    let t0 = std::time::Instant::now();
    let model = train_with(&data, &config, (config.epochs / 10).max(1), &mut |p| {
        println!("epoch {:6} loss {:.3e}", p.epoch, p.loss);
        Control::Continue
    })?;
    println!("trained in {:.2?}", t0.elapsed());
    for l in model.labels() {
        println!("pb {l}: {:?}", model.pb(l)?);
    }
    for (label, seq) in &data {
        let mut opts = RecogniserOptions::default();
        if std::env::var("START_TRAINED").is_ok() {
            opts.start_pb = Some(model.pb(label)?);
        }
        let rec = model.recognise(seq, &opts)?;
        let want = model.labels().iter().position(|l| l == label).unwrap();
        let w = config.window.min(seq.len());
        let right =
            rec.labels[w..].iter().filter(|&&l| l == want).count() as f64 / (seq.len() - w) as f64;
        let fixed = model.predict(seq, &PbChoice::Label(label.clone()))?;
        let net = one_step_rmse(seq, &fixed)?;
        let online = one_step_rmse(seq, &rec.prediction)?;
        let cv = one_step_rmse(seq, &constant_velocity(seq))?;
        let copy = one_step_rmse(seq, &copy_last(seq))?;
        let mut counts = vec![0usize; model.labels().len()];
        rec.labels[w..].iter().for_each(|&l| counts[l] += 1);
        let pb_end = &rec.pb[(seq.len() - 1) * rec.n_pb..];
        println!("  label counts {counts:?}, final pb {pb_end:.3?}");
        if std::env::var("TRACE").is_ok() {
            let trace: String = rec
                .labels
                .iter()
                .map(|&l| char::from(b'0' + l as u8))
                .collect();
            println!("  {trace}");
        }
        println!(
            "{label:7} right {:5.1}%  rmse mm fixed {:.2}/{:.2} online {:.2}/{:.2} cv {:.2}/{:.2} copy {:.2}/{:.2}",
            100.0 * right,
            net[0] * 1e3,
            net[1] * 1e3,
            online[0] * 1e3,
            online[1] * 1e3,
            cv[0] * 1e3,
            cv[1] * 1e3,
            copy[0] * 1e3,
            copy[1] * 1e3
        );
    }
    Ok(())
}
