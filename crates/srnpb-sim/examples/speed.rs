//! Time whole `sine` walks and print physics steps per second: `cargo run --release --example speed`.

use srnpb_sim::{SETTLE_TIME, WalkerOptions, simulate_preset};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs: usize = std::env::args().nth(1).map_or(Ok(5), |s| s.parse())?;
    let opts = WalkerOptions::default();
    let mut best = f64::MAX;
    let mut steps = 0.0;
    for _ in 0..runs {
        // CPU time of this thread (the machine is shared, wall time is not ours alone).
        let t0 = cpu_time();
        let tr = simulate_preset("sine", &opts)?;
        best = best.min(cpu_time() - t0);
        steps = (SETTLE_TIME + tr.t[tr.len() - 1]) * opts.physics_hz;
    }
    println!(
        "sine: {steps:.0} steps, best {:.1} ms, {:.0} steps/s, {:.0}x real time",
        best * 1e3,
        steps / best,
        steps / best / opts.physics_hz
    );
    Ok(())
}

/// Seconds this thread has run on a CPU, from /proc/thread-self/schedstat (ns).
fn cpu_time() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}
