//! Walk a preset, print a summary and write its CSV and SVG: `cargo run --example walk -- sine`.

use srnpb_sim::{WalkerOptions, plot, simulate_preset};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let name = std::env::args().nth(1).unwrap_or_else(|| "sine".into());
    let sway: f64 = std::env::args().nth(2).map_or(Ok(0.02), |s| s.parse())?;
    let arg = |i: usize, d: f64| {
        std::env::args()
            .nth(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let opts = WalkerOptions {
        sway,
        physics_hz: arg(3, 60.0),
        period: arg(4, 0.8),
        noise: arg(5, 0.0),
        seed: arg(6, 0.0) as u64,
        ..WalkerOptions::default()
    };
    let t0 = std::time::Instant::now();
    let tr = simulate_preset(&name, &opts)?;
    let secs = t0.elapsed().as_secs_f64();
    let n = tr.len();
    let dist: f64 = tr
        .xy()
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    println!(
        "{name}: {n} samples, {:.2} s walked, {dist:.3} m, {:.3} m/s, end ({:.3}, {:.3}), wall {secs:.2} s",
        tr.t[n - 1],
        dist / tr.t[n - 1],
        tr.x[n - 1],
        tr.y[n - 1]
    );
    let reference = srnpb_sim::PathSpec::preset(&name)?.points(0.002);
    let off = |p: &[f64; 2]| {
        reference
            .iter()
            .map(|q| (q[0] - p[0]).hypot(q[1] - p[1]))
            .fold(f64::MAX, f64::min)
    };
    let devs: Vec<f64> = tr.xy().iter().map(off).collect();
    let max = devs.iter().cloned().fold(0.0, f64::max);
    let rms = (devs.iter().map(|d| d * d).sum::<f64>() / n as f64).sqrt();
    println!("  off path: max {:.4} m, rms {:.4} m", max, rms);
    tr.write_csv(format!("/tmp/walk-{name}.csv"))?;
    plot::walk(
        std::path::Path::new(&format!("/tmp/walk-{name}.svg")),
        &tr,
        None,
    )?;
    Ok(())
}
