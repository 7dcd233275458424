//! srnpb-core: the SRNPB network, exact BPTT and its learning, recognition and generation modes.
//!
//! A simple recurrent (Elman) network with parametric bias units (Zhong, Weber & Wermter, ICANN
//! 2011): input, previous hidden state and PB outputs feed the hidden layer, which predicts the
//! next step. Each training sequence owns a PB vector; recognition moves the PB alone to explain
//! what is observed; generation runs the network in closed loop from a PB.
//!
//! ```
//! use srnpb_core::*;
//! let walk = |f: f64| -> Sequence {
//!     let rows: Vec<[f64; 2]> = (0..60).map(|t| [0.01 * t as f64, 0.03 * (f * t as f64).sin()]).collect();
//!     Sequence::from_xy(&rows).unwrap()
//! };
//! let data = vec![("slow".to_string(), walk(0.1)), ("fast".to_string(), walk(0.4))];
//! let config = Config { epochs: 50, ..Config::default() };
//! let model = train(&data, &config).unwrap();
//! let pred = model.predict(&data[0].1, &PbChoice::Label("slow".into())).unwrap();
//! assert_eq!(pred.len(), 60);
//! ```
//!
//! Numerics: f64 throughout; the inner loops use AVX2+FMA when the CPU has them (checked at run
//! time), so results are bit-identical run to run on one machine but may differ in the last bits
//! between machines with and without FMA.

#![warn(missing_docs)]

mod cancel;
mod classify;
mod config;
mod encoding;
mod error;
mod forecast_score;
mod generate;
mod io;
mod metrics;
mod model;
mod net;
pub mod paper;
mod period;
mod recognise;
mod resample;
mod sequence;
mod srnpb;
mod template;
mod train;

pub use cancel::{CHECK_EVERY, Cancel};
pub use classify::{Classification, POINTS as SHAPE_POINTS, normalise as normalise_shape};
pub use config::{
    Activation, Architecture, Config, Encoding, LabelRule, Optimizer, RecognitionRule, Schedule,
};
pub use error::{Error, MAX_NETWORK_VALUE, Result};
pub use forecast_score::{FORECAST, ForecastPlan, extrapolate, pooled};
pub use generate::CourseFit;
pub use io::{
    InputKind, MAX_INPUT_MB, MAX_MODEL_MB, MODEL_FORMAT, MODEL_VERSION, MODEL_VERSION_UNSEALED,
    Output, read_from, read_text, write_atomic,
};
pub use metrics::{constant_velocity, copy_last, one_step_rmse, rmse};
pub use model::{Model, PbChoice, train, train_with};
pub use period::{
    PERIOD_TOLERANCE, TimeUnit, Timed, TrainingPeriod, conform_training, needs_resampling,
};
pub use recognise::{Recogniser, RecogniserOptions, Recognition, RecognitionStep};
pub use resample::{resample, sample_period};
pub use sequence::Sequence;
pub use srnpb::{MAX_STEPS, MAX_UNIT_CHARS, Nearest, TrainingMeta, check_unit};
pub use template::{TemplateMetric, TemplateRecogniser};
pub use train::{Control, DIVERGENCE_GROWTH, Progress, Stage, Trainer};
