#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod cancel;
mod classify;
mod config;
mod encoding;
mod error;
mod evidence;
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
