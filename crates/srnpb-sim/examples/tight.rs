//! Walk half circles down to the tightest accepted radius: `cargo run --example tight`.
//! (With MIN_TURN_RADIUS lowered, no sway: r = 0.25 m 5..9 mm off, 0.2 m 15..18 mm, 0.15 m 9 cm.)

use srnpb_sim::{PathSpec, Turn, WalkerOptions, simulate};

fn main() {
    for radius in [0.3, 0.25, 0.2] {
        for sway in [0.0, 0.02, 0.03] {
            for turn in [Turn::Left, Turn::Right] {
                let path = PathSpec::HalfCircle { radius, turn };
                let opts = WalkerOptions {
                    sway,
                    ..WalkerOptions::default()
                };
                // Radii below MIN_TURN_RADIUS are refused: the refusal is printed.
                match simulate(&path, &opts) {
                    Ok(tr) => {
                        let reference = path.points(0.002);
                        let off = tr
                            .xy()
                            .iter()
                            .map(|p| {
                                reference
                                    .iter()
                                    .map(|q| (q[0] - p[0]).hypot(q[1] - p[1]))
                                    .fold(f64::MAX, f64::min)
                            })
                            .fold(0.0, f64::max);
                        println!("r {radius} sway {sway} {turn:?}: ok, max off {off:.4} m");
                    }
                    Err(e) => println!("r {radius} sway {sway} {turn:?}: {e}"),
                }
            }
        }
    }
}
