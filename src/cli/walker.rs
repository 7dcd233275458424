//! Walker options on the command line and the path argument (preset, JSON file or inline JSON).

use std::path::Path;

use clap::Args;
use srnpb_sim::{PRESETS, PathSpec, WalkerOptions};

use super::error::{CliError, Result, usage};
use super::set;

/// The simulated walker's options; each unset one keeps the simulator's default.
#[derive(Args, Debug, Clone, Default)]
pub struct WalkerArgs {
    /// Seed of the walker's noise.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Lateral sway of the torso (m, peak to peak).
    #[arg(long, allow_negative_numbers = true)]
    pub sway: Option<f64>,
    /// Gait period (s); shorter walks faster.
    #[arg(long, allow_negative_numbers = true)]
    pub period: Option<f64>,
    /// Sampling period of the recorded trajectory (s).
    #[arg(long, allow_negative_numbers = true)]
    pub sample: Option<f64>,
    /// Physics steps per second.
    #[arg(long, allow_negative_numbers = true)]
    pub physics_hz: Option<f64>,
    /// Standard deviation of position noise added to the record (m).
    #[arg(long, allow_negative_numbers = true)]
    pub noise: Option<f64>,
}

impl WalkerArgs {
    /// The options, validated by the simulator.
    pub fn options(&self) -> Result<WalkerOptions> {
        let mut o = WalkerOptions::default();
        set(&mut o.seed, self.seed);
        set(&mut o.sway, self.sway);
        set(&mut o.period, self.period);
        set(&mut o.sample, self.sample);
        set(&mut o.physics_hz, self.physics_hz);
        set(&mut o.noise, self.noise);
        o.validate()?;
        Ok(o)
    }
}

/// A path given as a preset name, a JSON file, or inline JSON (`{"kind":"line",...}`).
pub fn parse_path(arg: &str) -> Result<PathSpec> {
    let text = if arg.trim_start().starts_with('{') {
        arg.to_string()
    } else if PRESETS.contains(&arg) {
        return Ok(PathSpec::preset(arg)?);
    } else if Path::new(arg).is_file() {
        std::fs::read_to_string(arg).map_err(|source| CliError::Io {
            action: "read",
            path: arg.into(),
            source,
        })?
    } else {
        return Err(usage(format!(
            "path {arg:?} is neither a preset ({}) nor a JSON file nor inline JSON",
            PRESETS.join(", ")
        )));
    };
    let spec: PathSpec = serde_json::from_str(&text)
        .map_err(|e| usage(format!("path {arg:?} is not a valid path description: {e}")))?;
    spec.check_given()?;
    Ok(spec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_inline_json_and_garbage() {
        assert_eq!(
            parse_path("line").unwrap(),
            PathSpec::preset("line").unwrap()
        );
        let line = parse_path(r#"{"kind":"line","length":0.5,"heading":0.0}"#).unwrap();
        assert_eq!(
            line,
            PathSpec::Line {
                length: 0.5,
                heading: 0.0
            }
        );
        let err = parse_path("zigzag").unwrap_err().to_string();
        assert!(err.contains("zigzag") && err.contains("sine"), "{err}");
        let err = parse_path(r#"{"kind":"spiral"}"#).unwrap_err().to_string();
        assert!(err.contains("not a valid path"), "{err}");
    }
}
