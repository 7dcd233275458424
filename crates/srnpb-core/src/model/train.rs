//! Training a whole model: the time network, then the shape and the course networks and the
//! evidence readout.

use super::Model;
use crate::classify::train_shape;
use crate::config::Config;
use crate::error::{Error, Result};
use crate::evidence::{Evidence, ITERATIONS, train_evidence};
use crate::generate::train_course;
use crate::sequence::Sequence;
use crate::train::{Control, Progress, Stage, Trainer, sway_period, time_network};

/// Train on labelled sequences (positions in metres); each label owns a PB vector, shared by
/// all sequences of that label (several recordings of one pattern).
pub fn train(data: &[(String, Sequence)], config: &Config) -> Result<Model> {
    train_with(data, config, usize::MAX, &mut |_| Control::Continue)
}

/// Same as [`train`], calling `observer` every `every` epochs and at the last one;
/// [`Control::Stop`] ends training early and returns the model as it is then.
pub fn train_with(
    data: &[(String, Sequence)],
    config: &Config,
    every: usize,
    observer: &mut dyn FnMut(&Progress) -> Control,
) -> Result<Model> {
    if every == 0 {
        return Err(Error::param(
            "every",
            0,
            "the observer interval must be at least 1 epoch",
        ));
    }
    let mut stopped = false;
    let time = time_network(data, config, every, &mut |p: &Progress| {
        let answer = observer(p);
        stopped |= answer == Control::Stop;
        answer
    })?;
    let mut model = Model::of(time);
    if !stopped {
        // Whole-recording classification has its own network (see `classify/shape.rs`).
        model.shape = train_shape(data, &model.time.labels, config, every, observer)?.map(Box::new);
        model.course = train_course(data, config, every, observer)?.map(Box::new);
        model.evidence = evidence_readout(&model, data, config, every, observer)?.map(Box::new);
    }
    Ok(model)
}

/// The readout of [`crate::LabelRule::Evidence`], trained on the model's labels with the gait
/// period found in the recordings.
fn evidence_readout(
    model: &Model,
    data: &[(String, Sequence)],
    config: &Config,
    every: usize,
    observer: &mut dyn FnMut(&Progress) -> Control,
) -> Result<Option<Evidence>> {
    let labelled: Vec<(usize, &Sequence)> = data
        .iter()
        .map(|(label, seq)| Ok((model.time.label_index(label)?, seq)))
        .collect::<Result<_>>()?;
    let seqs: Vec<&[f64]> = data.iter().map(|(_, s)| s.as_slice()).collect();
    let period = if model.dim() == 2 {
        sway_period(&seqs)
    } else {
        None
    };
    train_evidence(
        &labelled,
        model.time.labels.len(),
        period,
        config.seed,
        &mut |epoch, loss| {
            (epoch % every == 0 || epoch == ITERATIONS)
                && observer(&Progress {
                    epoch,
                    epochs: ITERATIONS,
                    loss,
                    stage: Stage::Evidence,
                }) == Control::Stop
        },
    )
}

impl Trainer {
    /// The model as it stands.
    pub fn into_model(self) -> Model {
        self.model()
    }

    /// A copy of the model as it stands, training can go on (checkpoints, curves of a metric).
    pub fn model(&self) -> Model {
        Model::of(self.network())
    }
}
