//! Quick speed probe without criterion: `speed train <hidden> <epochs>` or `speed recognise <obs>`;
//! run under `perf stat -e cycles` to count cycles per step on a busy machine.

use srnpb_core::*;

fn walk(n: usize, f: f64) -> Sequence {
    let rows: Vec<[f64; 2]> = (0..n)
        .map(|t| {
            let s = 0.0025 * t as f64;
            [s, 0.2 * (f * s).sin() + 0.02 * (t as f64 * 0.26).sin()]
        })
        .collect();
    Sequence::from_xy(&rows).unwrap()
}

fn seq_for_warmup(data: &[(String, Sequence)]) -> &Sequence {
    &data[1].1
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let data: Vec<(String, Sequence)> = (0..3)
        .map(|i| (format!("w{i}"), walk(300, 2.0 + 3.0 * i as f64)))
        .collect();
    let n: usize = args
        .get(3)
        .or(args.get(2))
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    let t0 = std::time::Instant::now();
    let steps = match args.get(1).map(String::as_str) {
        Some("train") => {
            let hidden: usize = args[2].parse().unwrap();
            let config = Config {
                hidden,
                optimizer: Optimizer::Sgd,
                eta_bp: 1e-4,
                schedule: Schedule::Sequential,
                chunk: 0,
                ..Config::default()
            };
            let mut tr = Trainer::new(&data, &config).unwrap();
            for _ in 0..n {
                tr.epoch().unwrap();
            }
            n * tr.steps_per_epoch()
        }
        _ => {
            let mut config = Config { epochs: 30, ..Config::default() };
            if std::env::var("PAPER_RULE").is_ok() {
                config.recognition = RecognitionRule::Paper;
            }
            if std::env::var("WHOLE").is_ok() {
                config.chunk = 0;
            }
            if let Some(b) = std::env::var("BURN_IN").ok().and_then(|b| b.parse().ok()) {
                config.burn_in = b;
            }
            let model = train(&data, &config).unwrap();
            let window = std::env::var("WINDOW").ok().and_then(|b| b.parse().ok());
            let mut rec = model
                .recogniser(&RecogniserOptions {
                    window,
                    ..Default::default()
                })
                .unwrap();
            let t1 = std::time::Instant::now();
            for i in 0..n {
                rec.observe(seq_for_warmup(&data).row(i % 300)).unwrap();
            }
            let dt = t1.elapsed().as_secs_f64();
            println!("observe only: {:.0} obs/s", n as f64 / dt);
            rec.reset();
            let seq = &data[1].1;
            for i in 0..n {
                rec.observe(seq.row(i % seq.len())).unwrap();
            }
            n
        }
    };
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "{steps} steps in {dt:.3} s: {:.0} steps/s",
        steps as f64 / dt
    );
}
