//! Training a whole model: the time network, then the shape and the course networks and the
//! evidence readout.

use std::collections::HashMap;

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
    let grouped = reordered(data, Order::Grouped);
    let data = grouped.as_deref().unwrap_or(data);
    let mut stopped = false;
    let time = time_network(data, config, every, &mut |p: &Progress| {
        let answer = observer(p);
        stopped |= answer == Control::Stop;
        answer
    })?;
    let mut model = Model::of(time);
    if !stopped {
        // Whole-recording classification has its own network (see `classify/shape.rs`).
        let dealt = reordered(data, Order::Dealt);
        let shape_data = dealt.as_deref().unwrap_or(data);
        model.shape =
            train_shape(shape_data, &model.time.labels, config, every, observer)?.map(Box::new);
        model.course = train_course(data, config, every, observer)?.map(Box::new);
        model.evidence = evidence_readout(&model, data, config, every, observer)?.map(Box::new);
    }
    Ok(model)
}

/// How [`reordered`] orders recordings; labels rank in the order they first appear, and each
/// label's recordings in the order given.
#[derive(Clone, Copy)]
enum Order {
    /// Every recording of the first label, then of the second, and so on. Training visits
    /// recordings in order (per-sequence updates, noise draws), so without this the same
    /// recordings interleaved and grouped gave different models (G1: 0.939-0.961 by the order).
    Grouped,
    /// The first recording of every label, then every label's second, and so on. The shape
    /// networks train on them so: grouped, a long run of one label pulls the shared weights
    /// its way (G1: 0.939 grouped, 0.968 dealt; the time and course networks' results moved
    /// both ways, so they keep the groups).
    Dealt,
}

/// The recordings in `order`; None when they already are.
fn reordered(data: &[(String, Sequence)], order: Order) -> Option<Vec<(String, Sequence)>> {
    let mut rank: HashMap<&str, usize> = HashMap::new();
    let mut count: Vec<usize> = Vec::new();
    let keys: Vec<(usize, usize)> = data
        .iter()
        .map(|(label, _)| {
            let next = rank.len();
            let r = *rank.entry(label).or_insert(next);
            if r == count.len() {
                count.push(0);
            }
            let nth = count[r];
            count[r] += 1;
            match order {
                Order::Grouped => (r, nth),
                Order::Dealt => (nth, r),
            }
        })
        .collect();
    if keys.windows(2).all(|w| w[0] < w[1]) {
        return None;
    }
    let mut at: Vec<usize> = (0..data.len()).collect();
    at.sort_by_key(|&i| keys[i]);
    Some(at.into_iter().map(|i| data[i].clone()).collect())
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A recording of `n` rows along a curve of curvature `k`, started at phase `phase`.
    fn curve(n: usize, k: f64, phase: f64) -> Sequence {
        let mut h = phase;
        let mut p = [0.0, 0.0];
        let rows: Vec<[f64; 2]> = (0..n)
            .map(|_| {
                p = [p[0] + 0.01 * h.cos(), p[1] + 0.01 * h.sin()];
                h += k;
                p
            })
            .collect();
        Sequence::from_xy(&rows).unwrap()
    }

    #[test]
    fn the_same_recordings_interleaved_or_grouped_give_the_same_model() {
        let rec = |label: &str, i: usize| {
            let k = if label == "left" { 0.05 } else { -0.03 };
            (label.to_string(), curve(40 + 5 * i, k, 0.3 * i as f64))
        };
        let grouped_data: Vec<(String, Sequence)> = ["left", "right"]
            .iter()
            .flat_map(|l| (0..3).map(move |i| rec(l, i)))
            .collect();
        let interleaved: Vec<(String, Sequence)> = (0..3)
            .flat_map(|i| ["left", "right"].map(|l| rec(l, i)))
            .collect();
        assert!(reordered(&grouped_data, Order::Grouped).is_none());
        assert_eq!(
            reordered(&interleaved, Order::Grouped).as_deref(),
            Some(&grouped_data[..])
        );
        assert!(reordered(&interleaved, Order::Dealt).is_none());
        assert_eq!(
            reordered(&grouped_data, Order::Dealt).as_deref(),
            Some(&interleaved[..])
        );
        let config = Config {
            epochs: 4,
            ..Config::default()
        };
        let a = train(&grouped_data, &config).unwrap();
        let b = train(&interleaved, &config).unwrap();
        assert_eq!(a.labels(), ["left", "right"]);
        assert_eq!(a.to_json().unwrap(), b.to_json().unwrap());
        // Labels keep the order they first appear in.
        let swapped: Vec<(String, Sequence)> = interleaved[1..]
            .iter()
            .chain(&interleaved[..1])
            .cloned()
            .collect();
        assert_eq!(
            train(&swapped, &config).unwrap().labels(),
            ["right", "left"]
        );
    }
}
