//! Choosing how long to train on recordings kept aside ([`Config::holdout`]): the epoch count
//! whose online one-step error on them is lowest, epoch 0 (the untrained model) included.

use crate::cancel::Cancel;
use crate::config::Config;
use crate::error::Result;
use crate::recognise::{RecogniserOptions, Recognition};
use crate::sequence::Sequence;
use crate::srnpb::Srnpb;

/// With fewer recordings than this, every one is needed for training and none is kept aside.
pub(crate) const HOLDOUT_MIN: usize = 50;

/// Held-out scores per epoch checked; this many checks over a training run.
pub(crate) const CHECKS: usize = 20;

/// Splits `data` into the recordings to fit and those kept aside: every k-th recording
/// (k = 1 / holdout, rounded), when there are at least [`HOLDOUT_MIN`].
pub(crate) fn split(
    data: &[(String, Sequence)],
    config: &Config,
) -> (Vec<(String, Sequence)>, Vec<Sequence>) {
    if config.holdout <= 0.0 || data.len() < HOLDOUT_MIN {
        return (data.to_vec(), Vec::new());
    }
    let every = (1.0 / config.holdout).round().max(2.0) as usize;
    let (mut fit, mut held) = (Vec::new(), Vec::new());
    for (i, item) in data.iter().enumerate() {
        if i % every == every - 1 {
            held.push(item.1.clone());
        } else {
            fit.push(item.clone());
        }
    }
    (fit, held)
}

/// Mean squared one-step error of online recognition over the held-out recordings, from each
/// recording's second row on (metres², all coordinates).
pub(crate) fn score(net: &Srnpb, held: &[Sequence]) -> Result<f64> {
    let (mut sum, mut count) = (0.0, 0usize);
    for seq in held {
        let rec = Recognition::of(
            net,
            None,
            seq,
            &RecogniserOptions::default(),
            &Cancel::NEVER,
        )?;
        for t in 1..seq.len().saturating_sub(1) {
            let (pred, next) = (rec.prediction.row(t), seq.row(t + 1));
            sum += pred
                .iter()
                .zip(next)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>();
            count += seq.dim();
        }
    }
    Ok(if count == 0 { 0.0 } else { sum / count as f64 })
}
