//! Table 1 of the paper configuration along its training: the one-step RMSE (online recognition,
//! eq. 3) of every walk at checkpoints, so one run shows how many epochs a choice needs.
//!
//! `cargo run --release -p srnpb-core --example paper_table1 -- DIR`
//! DIR holds simulator CSVs named after the presets (e.g. `srnpb experiment`'s `walks/`).
//! Environment overrides: EPOCHS CHECK (checkpoint interval) SEED HIDDEN_ACT OUTPUT_ACT PB_SQUASH
//! (logistic|tanh|linear) INIT_SCALE PB_INIT.

#[path = "shared/walk_csv.rs"]
mod walk_csv;

use srnpb_core::*;
use walk_csv::read_csv;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let dir = std::path::PathBuf::from(args.get(1).map(String::as_str).unwrap_or("/tmp/walks"));
    let mut config = Config::paper();
    let num = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let act = |k: &str| {
        std::env::var(k).ok().map(|v| {
            serde_json::from_str::<Activation>(&format!("{v:?}")).expect("logistic|tanh|linear")
        })
    };
    if let Some(v) = num("EPOCHS") {
        config.epochs = v as usize;
    }
    if let Some(v) = num("SEED") {
        config.seed = v as u64;
    }
    if let Some(v) = num("INIT_SCALE") {
        config.init_scale = v;
    }
    if let Some(v) = num("PB_INIT") {
        config.pb_init = v;
    }
    if let Some(a) = act("HIDDEN_ACT") {
        config.hidden_activation = a;
    }
    if let Some(a) = act("OUTPUT_ACT") {
        config.output_activation = a;
    }
    if let Some(a) = act("PB_SQUASH") {
        config.pb_squash = a;
    }
    let check = num("CHECK")
        .map_or(config.epochs / 5, |v| v as usize)
        .max(1);
    let names = ["sine", "line", "circle", "sine2", "line2", "circle2"];
    let walks: Vec<(String, Sequence)> = names
        .iter()
        .map(|n| (n.to_string(), read_csv(&dir.join(format!("{n}.csv")))))
        .collect();
    // The experiment's training order.
    let train_set: Vec<(String, Sequence)> = ["sine", "circle", "line"]
        .iter()
        .map(|n| walks.iter().find(|(w, _)| w == n).unwrap().clone())
        .collect();
    let t0 = std::time::Instant::now();
    let mut trainer = Trainer::new(&train_set, &config)?;
    for epoch in 1..=config.epochs {
        let loss = trainer.epoch()?;
        if epoch % check != 0 && epoch != config.epochs {
            continue;
        }
        let model = trainer.model();
        let mut line = format!(
            "epoch {epoch:6} loss {loss:.3e} {:5.1}s",
            t0.elapsed().as_secs_f64()
        );
        let mut pass = true;
        for (name, seq) in &walks {
            let rec = model.recognise(seq, &RecogniserOptions::default())?;
            let e = one_step_rmse(seq, &rec.prediction)?;
            let fixed = model.predict(seq, &PbChoice::Label(paper::family(name).into()))?;
            let f = one_step_rmse(seq, &fixed)?;
            let paper = paper::paper_rmse(name).expect("a paper walk");
            let ok = e[0] <= paper.x && e[1] <= paper.y;
            if paper.trained {
                pass &= ok;
            }
            let mark = if ok { ' ' } else { '!' };
            line += &format!(
                " | {name} {:.1}/{:.1}{mark}({:.1}/{:.1})",
                e[0] * 1e3,
                e[1] * 1e3,
                f[0] * 1e3,
                f[1] * 1e3
            );
        }
        line += if pass { "  PASS" } else { "" };
        println!("{line}");
    }
    let model = trainer.into_model();
    for l in model.labels() {
        println!("pb {l:7} {:.3?}", model.pb(l)?);
    }
    // TRACE=walk prints that walk's online PB and one-step error every 5 steps.
    if let Ok(name) = std::env::var("TRACE")
        && let Some((_, seq)) = walks.iter().find(|(w, _)| *w == name)
    {
        let rec = model.recognise(seq, &RecogniserOptions::default())?;
        for t in (0..seq.len() - 1).step_by(5) {
            let (p, a) = (rec.prediction.row(t), seq.row(t + 1));
            println!(
                "t {t:4} pb {:.3?} err mm {:6.1} {:6.1}",
                &rec.pb[t * 3..t * 3 + 3],
                (p[0] - a[0]) * 1e3,
                (p[1] - a[1]) * 1e3
            );
        }
    }
    Ok(())
}
