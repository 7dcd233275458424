//! One trained SRNPB: its network, codec, labels and their PBs. A model holds three kinds of
//! them (the time network, the course networks, the shape networks); the parts that train and
//! run one take it as an argument, so none of them depends on the model that holds them.

use serde::{Deserialize, Serialize};

use crate::cancel::Cancel;
use crate::config::{Activation, Config};
use crate::encoding::{Codec, CodecState};
use crate::error::{Error, Result, check_finite};
use crate::metrics::argmin;
use crate::net::{Net, Workspace};
use crate::sequence::Sequence;

/// Most rows generation and forecasting produce in one call.
pub const MAX_STEPS: usize = 10_000_000;

/// How training went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingMeta {
    /// Epochs run.
    pub epochs: usize,
    /// Loss of the last epoch (mean squared error, network units); NaN before any epoch
    /// (written as null in JSON).
    #[serde(deserialize_with = "null_as_nan")]
    pub final_loss: f64,
    /// Initialisation seed.
    pub seed: u64,
    /// Loss of every epoch.
    pub loss_history: Vec<f64>,
    /// Training ended before the configured epochs (observer stop or loss target reached).
    pub stopped_early: bool,
    /// Seconds between the rows the model was trained on, when known: walks at another period
    /// must be resampled to it, the model learned dynamics per step.
    #[serde(default)]
    pub sample_period: Option<f64>,
    /// Unit of the positions (`m`, `mm`, `px`, ...), when the trainer named one: summaries say
    /// it, and "data units" without it.
    #[serde(default)]
    pub unit: Option<String>,
}

/// Longest unit name a model records.
pub const MAX_UNIT_CHARS: usize = 32;

/// Refuses a unit name that is empty, too long, or holds control characters or commas (it is
/// printed in summaries and CSV headers).
pub fn check_unit(unit: Option<&str>) -> Result<()> {
    match unit {
        Some(u)
            if u.trim().is_empty()
                || u.trim() != u
                || u.chars().count() > MAX_UNIT_CHARS
                || u.chars().any(|c| c.is_control() || c == ',') =>
        {
            Err(Error::param(
                "unit",
                u,
                &format!(
                    "must be 1 to {MAX_UNIT_CHARS} characters without surrounding spaces, \
                     commas or control characters"
                ),
            ))
        }
        _ => Ok(()),
    }
}

/// Refuses a sample period that is not finite and positive.
pub(crate) fn check_sample_period(period: Option<f64>) -> Result<()> {
    match period {
        Some(p) if !(p.is_finite() && p > 0.0) => {
            Err(Error::param("sample_period", p, "must be finite and > 0"))
        }
        _ => Ok(()),
    }
}

/// Reads a number, or null (how serde_json writes NaN) as NaN.
fn null_as_nan<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The trained pattern nearest to a PB vector.
#[derive(Clone, Debug, PartialEq)]
pub struct Nearest {
    /// Index into [`crate::Model::labels`].
    pub label: usize,
    /// Euclidean distance in PB output space.
    pub distance: f64,
    /// Inverse-square-distance weights over labels, summing to one.
    pub confidence: Vec<f64>,
}

/// A trained SRNPB/RNNPB network with what running it needs: the weights, the codec between
/// positions and network units, and one PB per label.
#[derive(Clone, Debug)]
pub(crate) struct Srnpb {
    pub config: Config,
    pub net: Net,
    pub codec: Codec,
    pub labels: Vec<String>,
    pub pb_u: Vec<Vec<f64>>,
    pub pb_p: Vec<Vec<f64>>,
    /// The first rows of each label's first training sequence, relative to its first row
    /// (metres, row-major): how the pattern sets off, for a closed loop from one start position.
    pub start_rows: Vec<Vec<f64>>,
    pub meta: TrainingMeta,
}

impl Srnpb {
    pub(crate) fn from_parts(
        config: Config,
        net: Net,
        codec: Codec,
        labels: Vec<String>,
        pb_u: Vec<Vec<f64>>,
        start_rows: Vec<Vec<f64>>,
        meta: TrainingMeta,
    ) -> Srnpb {
        let pb_p = pb_u
            .iter()
            .map(|u| {
                let mut p = vec![0.0; u.len()];
                net.squash(u, &mut p);
                p
            })
            .collect();
        Srnpb {
            config,
            net,
            codec,
            labels,
            pb_u,
            pb_p,
            start_rows,
            meta,
        }
    }

    /// Width of a position row (2 for walks).
    pub fn dim(&self) -> usize {
        self.codec.dim
    }

    pub(crate) fn label_index(&self, label: &str) -> Result<usize> {
        self.labels
            .iter()
            .position(|l| l == label)
            .ok_or_else(|| Error::UnknownLabel(label.to_string()))
    }

    /// The one rule for PB vectors given from outside (`generate`, `predict`, `nearest`,
    /// `start_pb`): as many values as PB units, each inside the open range of the PB squash
    /// ((-1, 1) for tanh, (0, 1) for logistic, any finite value for linear), the values a
    /// PB output can take. Nothing is clipped.
    pub(crate) fn check_pb(&self, p: &[f64], name: &'static str) -> Result<()> {
        if p.len() != self.config.pb {
            return Err(Error::PbLength {
                expected: self.config.pb,
                got: p.len(),
            });
        }
        check_finite("PB vector", p)?;
        let (inside, range): (fn(f64) -> bool, &str) = match self.config.pb_squash {
            Activation::Linear => return Ok(()),
            Activation::Tanh => (|v| v.abs() < 1.0, "(-1, 1) of the tanh"),
            Activation::Logistic => (|v| v > 0.0 && v < 1.0, "(0, 1) of the logistic"),
        };
        match p.iter().position(|&v| !inside(v)) {
            Some(k) => Err(Error::param(
                name,
                p[k],
                &format!("value {k} lies outside the open range {range} PB squash"),
            )),
            None => Ok(()),
        }
    }

    /// PB internal values u for outputs p (the inverse squash); p must pass [`Srnpb::check_pb`].
    pub(crate) fn pb_internal(&self, p: &[f64]) -> Result<Vec<f64>> {
        self.check_pb(p, "start_pb")?;
        Ok(p.iter()
            .map(|&v| match self.config.pb_squash {
                Activation::Linear => v,
                Activation::Tanh => v.atanh(),
                Activation::Logistic => (v / (1.0 - v)).ln(),
            })
            .collect())
    }

    pub(crate) fn check_seq(&self, seq: &Sequence, what: &str) -> Result<()> {
        if seq.dim() != self.dim() {
            return Err(Error::WidthMismatch {
                what: what.to_string(),
                expected: self.dim(),
                got: seq.dim(),
            });
        }
        if seq.is_empty() {
            return Err(Error::EmptySequence {
                label: String::new(),
            });
        }
        Ok(())
    }

    /// Refuses step counts that could not be allocated.
    pub(crate) fn check_steps(name: &'static str, steps: usize) -> Result<()> {
        if steps > MAX_STEPS {
            return Err(Error::param(
                name,
                steps,
                &format!("must be at most {MAX_STEPS} rows"),
            ));
        }
        Ok(())
    }
}

/// Nearest trained PB and inverse-square-distance confidences (scale-free, sum to one).
pub(crate) fn nearest(trained: &[Vec<f64>], p: &[f64]) -> Nearest {
    let mut confidence: Vec<f64> = trained
        .iter()
        .map(|q| q.iter().zip(p).map(|(a, b)| (a - b) * (a - b)).sum::<f64>())
        .collect();
    let (label, d2) = argmin(&confidence);
    if d2 == 0.0 {
        confidence
            .iter_mut()
            .enumerate()
            .for_each(|(i, c)| *c = if i == label { 1.0 } else { 0.0 });
    } else {
        confidence.iter_mut().for_each(|c| *c = 1.0 / *c);
        let sum: f64 = confidence.iter().sum();
        confidence.iter_mut().for_each(|c| *c /= sum);
    }
    Nearest {
        label,
        distance: d2.sqrt(),
        confidence,
    }
}

/// Closed loop from `input` (the encoded current observation) and the context entering it:
/// each output is decoded to a position, which is encoded as the next input.
#[allow(clippy::too_many_arguments)]
pub(crate) fn roll_out(
    net: &Net,
    codec: &Codec,
    st: &mut CodecState,
    ctx: &mut [f64],
    mut input: Vec<f64>,
    p: &[f64],
    steps: usize,
    cancel: &Cancel,
) -> Result<Sequence> {
    let dim = codec.dim;
    let shape = net.shape;
    let mut ws = Workspace::new(&shape, 1);
    let mut out = vec![0.0; steps * dim];
    for t in 0..steps {
        cancel.check_at(t)?;
        net.forward(&mut ws, &input, 1, p, ctx);
        let row = &mut out[t * dim..(t + 1) * dim];
        codec.decode(st, ws.out(&shape, 0), row);
        ctx.copy_from_slice(ws.ctx_out(&shape, 0));
        codec.encode(st, row, &mut input);
    }
    Ok(Sequence::from_parts(dim, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_confidence_sums_to_one() {
        let trained = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 2.0]];
        let n = nearest(&trained, &[0.9, 0.1]);
        assert_eq!(n.label, 1);
        assert!((n.distance - 0.02f64.sqrt()).abs() < 1e-15);
        assert!((n.confidence.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(n.confidence[1] > 0.9);
        let exact = nearest(&trained, &[0.0, 2.0]);
        assert_eq!(
            (exact.label, exact.distance, exact.confidence.clone()),
            (2, 0.0, vec![0.0, 0.0, 1.0])
        );
    }
}
