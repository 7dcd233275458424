#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod atomic;
mod cancel;
mod classify;
mod config;
mod course;
mod encoding;
mod ensemble;
mod error;
mod forecast_score;
mod gait;
mod holdout;
mod input;
mod kernels;
mod lanes;
mod metrics;
mod model;
mod model_file;
mod network;
mod optimizer;
pub mod paper;
mod period;
mod recognise;
mod resample;
mod sequence;
mod shape;
mod template;
mod train;

pub use atomic::{Output, write_atomic};
pub use cancel::{CHECK_EVERY, Cancel};
pub use classify::Classification;
pub use config::{
    Activation, Architecture, Config, Encoding, LabelRule, Optimizer, RecognitionRule, Schedule,
};
pub use course::CourseFit;
pub use error::{Error, MAX_NETWORK_VALUE, Result};
pub use forecast_score::{FORECAST, ForecastPlan, extrapolate, pooled};
pub use input::{InputKind, MAX_INPUT_MB, MAX_MODEL_MB, read_from, read_text};
pub use metrics::{constant_velocity, copy_last, one_step_rmse, rmse};
pub use model::{MAX_STEPS, MAX_UNIT_CHARS, Model, Nearest, PbChoice, TrainingMeta, check_unit};
pub use model_file::{MODEL_FORMAT, MODEL_VERSION, MODEL_VERSION_UNSEALED};
pub use period::{
    PERIOD_TOLERANCE, TimeUnit, Timed, TrainingPeriod, conform_training, needs_resampling,
};
pub use recognise::{Recogniser, RecogniserOptions, Recognition, RecognitionStep};
pub use resample::{resample, sample_period};
pub use sequence::Sequence;
pub use shape::{POINTS as SHAPE_POINTS, normalise as normalise_shape};
pub use template::{TemplateMetric, TemplateRecogniser};
pub use train::{Control, DIVERGENCE_GROWTH, Progress, Stage, Trainer, train, train_with};
