//! Walker and recorder options, named as in the Python API.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// How the walker walks and how its trajectory is recorded.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkerOptions {
    /// Seed of the start-pose and recording noise (no effect while `noise` is 0).
    pub seed: u64,
    /// Lateral sway amplitude of the torso, metres either side of its course, once per gait
    /// cycle like a biped shifting its weight from foot to foot. 0 = the hexapod's own gait
    /// (about 1 mm).
    pub sway: f64,
    /// Gait cycle, seconds; sets the walking speed (0.8 s: about 0.1 m/s, NAO-like).
    pub period: f64,
    /// Recorder sampling period, seconds (Webots' supervisors sample every 20..32 ms).
    pub sample: f64,
    /// Physics steps per second.
    pub physics_hz: f64,
    /// Standard deviation of the noise, metres, on the recorded x and y and on the start
    /// position (the start heading gets `10 * noise` radians, i.e. 1 cm -> 0.1 rad).
    pub noise: f64,
}

impl Default for WalkerOptions {
    /// Sway is on by default (2 cm): the paper's recordings wobble 2..3 cm either side of the
    /// course (its Fig. 2c), and without it a one-step predictor has almost nothing to learn.
    fn default() -> Self {
        WalkerOptions {
            seed: 0,
            sway: 0.02,
            period: 0.8,
            sample: 0.032,
            physics_hz: 60.0,
            noise: 0.0,
        }
    }
}

/// Largest sway accepted, metres: every preset was walked with it (at most 5.3 cm off the
/// path); beyond it the roll gets so large that curves are left by a decimetre.
pub const MAX_SWAY: f64 = 0.03;

fn check(name: &'static str, v: f64, lo: f64, hi: f64, what: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(Error::InvalidOption {
            name,
            value: format!("{v:?}"),
            reason: format!("must be {what} in [{lo}, {hi}]"),
        })
    }
}

impl WalkerOptions {
    /// Refuse values the walker cannot use, naming the option and value.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("period", self.period),
            ("sample", self.sample),
            ("physics_hz", self.physics_hz),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidOption {
                    name,
                    value: format!("{v:?}"),
                    reason: "must be positive and finite".into(),
                });
            }
        }
        check("physics_hz", self.physics_hz, 30.0, 2000.0, "a rate (Hz)")?;
        check("period", self.period, 0.4, 4.0, "a gait cycle (s)")?;
        let dt = 1.0 / self.physics_hz;
        if self.sample < dt * (1.0 - 1e-9) {
            return Err(Error::InvalidOption {
                name: "sample",
                value: format!("{:?}", self.sample),
                reason: format!(
                    "is shorter than the physics step 1/physics_hz = {dt:.6} s; raise physics_hz \
                     or sample"
                ),
            });
        }
        check("sample", self.sample, 0.0, 1.0, "a sampling period (s)")?;
        check("sway", self.sway, 0.0, MAX_SWAY, "an amplitude (m)")?;
        check("noise", self.noise, 0.0, 0.05, "a standard deviation (m)")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_named() {
        WalkerOptions::default().validate().unwrap();
        let bad = |o: WalkerOptions| o.validate().unwrap_err().to_string();
        let d = WalkerOptions::default;
        let e = bad(WalkerOptions { period: 0.0, ..d() });
        assert!(e.contains("period = 0") && e.contains("positive"), "{e}");
        let e = bad(WalkerOptions {
            sample: f64::NAN,
            ..d()
        });
        assert!(e.contains("sample = NaN"), "{e}");
        let e = bad(WalkerOptions {
            sample: 0.01,
            ..d()
        });
        assert!(e.contains("physics step"), "{e}");
        // 0.01 s is fine at 120 Hz.
        WalkerOptions {
            sample: 0.01,
            physics_hz: 120.0,
            ..d()
        }
        .validate()
        .unwrap();
        let e = bad(WalkerOptions {
            physics_hz: -60.0,
            ..d()
        });
        assert!(e.contains("physics_hz = -60"), "{e}");
        let e = bad(WalkerOptions { sway: -0.01, ..d() });
        assert!(e.contains("sway = -0.01"), "{e}");
        // Huge values print short, not with all 309 digits.
        let e = bad(WalkerOptions { sway: 1e308, ..d() });
        assert!(e.contains("sway = 1e308:"), "{e}");
        let e = bad(WalkerOptions {
            noise: f64::INFINITY,
            ..d()
        });
        assert!(e.contains("noise = inf"), "{e}");
    }

    #[test]
    fn serde_fills_missing_fields_and_refuses_unknown_ones() {
        let o: WalkerOptions = serde_json::from_str(r#"{"seed": 7, "sway": 0.0}"#).unwrap();
        assert_eq!(
            o,
            WalkerOptions {
                seed: 7,
                sway: 0.0,
                ..WalkerOptions::default()
            }
        );
        assert!(serde_json::from_str::<WalkerOptions>(r#"{"speed": 1}"#).is_err());
    }
}
