//! Config fields from the environment, for the measuring examples (a bad value is ignored or
//! panics: these are developer tools).
//!
//! EPOCHS ETA_R WINDOW BURN_IN CHUNK DAMPING ETA_PB ETA_BP SEED HIDDEN PB SMOOTH SPAN PB_INIT
//! TRAIN_NOISE CLOSED RESIDUAL (0|1) BUDGET ENCODING (position|displacement|egocentric) PAPER_RULE (set: eq. 3).

use srnpb_core::{Config, RecognitionRule};

/// `config` with every field the environment names set to its value.
pub fn from_env(mut config: Config) -> Config {
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let set = |v: Option<f64>, f: &mut dyn FnMut(f64)| {
        if let Some(v) = v {
            f(v)
        }
    };
    set(env("EPOCHS"), &mut |v| config.epochs = v as usize);
    set(env("ETA_R"), &mut |v| config.eta_r = v);
    set(env("WINDOW"), &mut |v| config.window = v as usize);
    set(env("BURN_IN"), &mut |v| config.burn_in = v as usize);
    set(env("CHUNK"), &mut |v| config.chunk = v as usize);
    set(env("DAMPING"), &mut |v| config.damping = v);
    set(env("ETA_PB"), &mut |v| config.eta_pb = v);
    set(env("ETA_BP"), &mut |v| config.eta_bp = v);
    set(env("SEED"), &mut |v| config.seed = v as u64);
    set(env("SMOOTH"), &mut |v| config.heading_smoothing = v);
    set(env("SPAN"), &mut |v| config.heading_span = v as usize);
    set(env("PB_INIT"), &mut |v| config.pb_init = v);
    set(env("HIDDEN"), &mut |v| config.hidden = v as usize);
    set(env("PB"), &mut |v| config.pb = v as usize);
    set(env("TRAIN_NOISE"), &mut |v| config.train_noise = v);
    set(env("CLOSED"), &mut |v| config.closed_loop = v);
    set(env("RESIDUAL"), &mut |v| config.residual = v != 0.0);
    set(env("BUDGET"), &mut |v| config.step_budget = v as usize);
    if let Ok(e) = std::env::var("ENCODING") {
        config.encoding =
            serde_json::from_str(&format!("{e:?}")).expect("position|displacement|egocentric");
    }
    if std::env::var("PAPER_RULE").is_ok() {
        config.recognition = RecognitionRule::Paper;
    }
    config
}
