//! The shape network: a second SRNPB inside a model, trained on whole recordings normalised as
//! the $1 recognizer does and run in closed loop, so its PB has to carry the whole shape.
//!
//! Why a second network: the model's own network is trained one step ahead on raw positions
//! (metres, the recording's rate), where the input alone predicts the next step and the PB
//! learns little; and raw positions change with scale, place, sampling rate and drawing speed.
//! Resampling every recording to [`POINTS`] points by arc length removes rate and speed,
//! centring removes place, dividing by the larger bounding-box side removes scale; the
//! orientation is kept (a left bracket is a mirrored right one). Trained in closed loop from the
//! first point, the network sees nothing of the recording but its start, so what it draws must
//! come from the PB.

use serde::{Deserialize, Serialize};

use super::Fitter;
use crate::config::{
    Activation, Config, Encoding, MAX_MEMBERS, Optimizer, RecognitionRule, Schedule,
};
use crate::error::{Error, Result};
use crate::sequence::Sequence;
use crate::srnpb::Srnpb;
use crate::train::train_side_by_side;
use crate::train::{Control, Progress, Stage, rms_step};

/// Points every recording is resampled to by arc length (the $1 recognizer's 64).
pub const POINTS: usize = 64;

/// Most points a model file may ask for.
const MAX_POINTS: usize = 100_000;
/// Hidden units of the shape network. Measured on G1 (every 6th test recording, 480): 20 hidden
/// 0.935, 32 hidden 0.946.
const HIDDEN: usize = 32;
/// PB units of the shape network: the whole shape has to pass through them (the study: 3 PB
/// 0.73-0.94 depending on the loss, 6 PB 0.94).
const PB: usize = 6;
/// Sd of the fresh noise on the normalised training points every epoch, 1 % of the shape's size
/// (converted to the RMS step, the unit of `Config::train_noise`):
/// other writers draw the same shape a little differently (G1: 0.892 without, 0.935 with 0.01
/// and with 0.02).
const NOISE: f64 = 0.01;

/// Step evaluations (epochs x steps per epoch) each shape network trains for at most (three of
/// 30 M: G1 0.961; 40 M: 0.966; 60 M: 0.971): 1000
/// recordings get 630 epochs, 240 get 2640.
const STEP_BUDGET: usize = 40_000_000;
/// Fewest shape epochs, whatever the data size (still capped by [`Config::epochs`]).
const MIN_EPOCHS: usize = 300;
/// Most shape epochs: small sets converge well before this.
const MAX_EPOCHS: usize = 4000;

/// The trained shape networks and what classification needs beside them.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "ShapeNetFile")]
pub(crate) struct ShapeNet {
    /// Points each recording is resampled to.
    pub points: usize,
    /// The networks, each trained from its own seed (at least one).
    pub members: Vec<Member>,
}

/// One shape network.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct Member {
    /// The scale of its errors: the median closed-loop error of the training recordings under
    /// their own PB, which classification divides by (and the confidences' softmax temperature).
    pub temperature: f64,
    /// The network, trained on normalised recordings; its labels (one PB each) are the parent
    /// model's, in the same order.
    pub net: Srnpb,
}

/// A model file's shape networks: `members`, or the one `temperature` and `net` that files
/// written before there were several hold.
#[derive(Deserialize)]
struct ShapeNetFile {
    points: usize,
    #[serde(default)]
    members: Vec<Member>,
    temperature: Option<f64>,
    net: Option<Srnpb>,
}

impl TryFrom<ShapeNetFile> for ShapeNet {
    type Error = String;

    fn try_from(f: ShapeNetFile) -> std::result::Result<ShapeNet, String> {
        let members = match (f.members.is_empty(), f.temperature, f.net) {
            (false, None, None) => f.members,
            (true, Some(temperature), Some(net)) => vec![Member { temperature, net }],
            _ => return Err("shape: give either `members` or one `temperature` and `net`".into()),
        };
        Ok(ShapeNet {
            points: f.points,
            members,
        })
    }
}

impl ShapeNet {
    /// Checks what a model file cannot guarantee: every member with the parent's `labels` in
    /// the same order, a usable temperature and the encoding classification assumes; a usable
    /// resolution.
    pub fn validate(&self, labels: &[String]) -> Result<()> {
        let bad = |what: String| Err(Error::ModelFormat(what));
        if !(2..=MAX_POINTS).contains(&self.points) {
            return bad("points out of range".into());
        }
        if !(1..=MAX_MEMBERS).contains(&self.members.len()) {
            return bad(format!("1 to {MAX_MEMBERS} shape networks expected"));
        }
        for (i, m) in self.members.iter().enumerate() {
            if m.net.labels != labels {
                return bad(format!("member {i}: labels differ from the model's"));
            }
            if !(m.temperature.is_finite() && m.temperature > 0.0) {
                return bad(format!("member {i}: temperature must be finite and > 0"));
            }
            if m.net.config.encoding != Encoding::Position {
                return bad(format!(
                    "member {i}: the shape network must use the position encoding"
                ));
            }
        }
        Ok(())
    }
}

/// The recording resampled to `points` rows evenly spaced along its path, centred on their mean
/// and divided by the larger side of their bounding box: the same for any scale, place,
/// sampling rate and drawing speed of one shape.
pub fn normalise(seq: &Sequence, points: usize) -> Result<Sequence> {
    let (dim, n) = (seq.dim(), seq.len());
    if n < 2 {
        return Err(Error::TooShort {
            label: String::new(),
            len: n,
            min: 2,
        });
    }
    let dist = |a: &[f64], b: &[f64]| -> f64 {
        let d2 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
        if d2.is_finite() {
            return d2.sqrt();
        }
        // A step past 1e154 overflows when squared: the same length, over its largest part.
        let m = a
            .iter()
            .zip(b)
            .fold(0.0, |m: f64, (x, y)| m.max((x - y).abs()));
        m * a
            .iter()
            .zip(b)
            .map(|(x, y)| ((x - y) / m).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let mut cum = Vec::with_capacity(n);
    cum.push(0.0);
    for t in 1..n {
        cum.push(cum[t - 1] + dist(seq.row(t - 1), seq.row(t)));
    }
    let total = cum[n - 1];
    if !(total > 0.0 && total.is_finite()) {
        return Err(Error::param(
            "sequence",
            total,
            "a recording to classify must move (its path length is not positive and finite)",
        ));
    }
    let mut out = vec![0.0; points * dim];
    let mut seg = 1;
    for k in 0..points {
        let s = total * k as f64 / (points - 1) as f64;
        while seg < n - 1 && cum[seg] < s {
            seg += 1;
        }
        let (a, b) = (seq.row(seg - 1), seq.row(seg));
        let len = cum[seg] - cum[seg - 1];
        let f = if len > 0.0 {
            ((s - cum[seg - 1]) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        for j in 0..dim {
            out[k * dim + j] = a[j] + f * (b[j] - a[j]);
        }
    }
    let mut side = 0.0f64;
    for j in 0..dim {
        let col = out.iter().skip(j).step_by(dim);
        let mean = col.clone().sum::<f64>() / points as f64;
        let (lo, hi) = col.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
        side = side.max(hi - lo);
        out.iter_mut().skip(j).step_by(dim).for_each(|v| *v -= mean);
    }
    out.iter_mut().for_each(|v| *v /= side);
    Sequence::new(dim, out)
}

/// A shape network's settings, from the model's config: position encoding of the normalised
/// points, one whole closed-loop piece per recording, epochs from the data size.
fn shape_config(config: &Config, steps_per_epoch: usize, noise: f64, seed: u64) -> Config {
    let epochs = (STEP_BUDGET / steps_per_epoch.max(1)).clamp(MIN_EPOCHS, MAX_EPOCHS);
    Config {
        hidden: HIDDEN,
        pb: PB,
        hidden_activation: Activation::Tanh,
        pb_squash: Activation::Tanh,
        output_activation: Activation::Linear,
        encoding: Encoding::Position,
        optimizer: Optimizer::Adam {
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        },
        eta_bp: 0.003,
        eta_pb: 0.001,
        clip: Some(10.0),
        epochs: epochs.min(config.epochs),
        loss_target: None,
        schedule: Schedule::Batch,
        recognition: RecognitionRule::GaussNewton,
        burn_in: 0,
        chunk: 0,
        closed_loop: 1.0,
        // The points are already scale-free and their count fixed: no skip path, budget or
        // held-out choice of the time network; the noise is given in its unit (the RMS step).
        residual: false,
        step_budget: 0,
        holdout: 0.0,
        train_noise: noise,
        pb_init: 0.0,
        // A shape network classifies nothing itself.
        shape_networks: 0,
        seed,
        ..config.clone()
    }
}

/// Trains the shape network on labelled recordings (`labels`: the parent model's labels, every
/// recording's label among them); None with fewer than two labels, where there is nothing to
/// tell apart.
pub(crate) fn train_shape(
    data: &[(String, Sequence)],
    labels: &[String],
    config: &Config,
    every: usize,
    observer: &mut dyn FnMut(&Progress) -> Control,
) -> Result<Option<ShapeNet>> {
    let members = config.shape_networks;
    if labels.len() < 2 || members == 0 {
        return Ok(None);
    }
    // A recording that does not move (a pedestrian standing, a 1-row stub) has no shape; a label
    // left without any recording means no shape network, and classify says so.
    let normalised: Vec<(String, Sequence)> = data
        .iter()
        .filter_map(|(label, seq)| Some((label.clone(), normalise(seq, POINTS).ok()?)))
        .collect();
    if labels
        .iter()
        .any(|l| !normalised.iter().any(|(m, _)| m == l))
    {
        return Ok(None);
    }
    let slices: Vec<&[f64]> = normalised.iter().map(|(_, s)| s.as_slice()).collect();
    let (steps, noise) = (
        normalised.len() * (POINTS - 1),
        NOISE / rms_step(&slices, 2),
    );
    let configs: Vec<Config> = (0..members)
        .map(|m| shape_config(config, steps, noise, config.seed.wrapping_add(m as u64)))
        .collect();
    let nets = train_side_by_side(&normalised, &configs, Stage::Shape, every, observer)?;
    Ok(Some(ShapeNet {
        points: POINTS,
        members: nets
            .into_iter()
            .map(|net| member(net, &normalised, labels))
            .collect(),
    }))
}

/// A trained shape network with its temperature: the median of its own recordings' fit errors,
/// so that members of different sharpness weigh alike in the average.
fn member(net: Srnpb, data: &[(String, Sequence)], labels: &[String]) -> Member {
    debug_assert_eq!(net.labels, labels);
    let mut fitter = Fitter::new(&net);
    let mut fits: Vec<f64> = data
        .iter()
        .map(|(label, s)| fitter.error(s, net.label_index(label).expect("a trained label")))
        .collect();
    fits.sort_by(f64::total_cmp);
    let temperature = fits[fits.len() / 2].max(f64::MIN_POSITIVE);
    Member { temperature, net }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(n: usize, r: f64, c: (f64, f64)) -> Sequence {
        let rows: Vec<[f64; 2]> = (0..n)
            .map(|t| {
                // Uneven speed: the angle grows quadratically.
                let a = std::f64::consts::TAU * (t as f64 / (n - 1) as f64).powi(2);
                [c.0 + r * a.cos(), c.1 + r * a.sin()]
            })
            .collect();
        Sequence::from_xy(&rows).unwrap()
    }

    #[test]
    fn normalised_shape_is_free_of_scale_place_and_rate() {
        let a = normalise(&circle(50, 1.0, (0.0, 0.0)), 64).unwrap();
        let b = normalise(&circle(200, 37.0, (500.0, -20.0)), 64).unwrap();
        assert_eq!((a.len(), a.dim()), (64, 2));
        for (x, y) in a.as_slice().iter().zip(b.as_slice()) {
            assert!((x - y).abs() < 0.01, "{x} vs {y}");
        }
        // Centred, larger side 1, evenly spaced along the path.
        let mean_x: f64 = a.as_slice().iter().step_by(2).sum::<f64>() / 64.0;
        assert!(mean_x.abs() < 1e-12);
        let xs: Vec<f64> = a.as_slice().iter().step_by(2).copied().collect();
        let side = xs.iter().cloned().fold(f64::MIN, f64::max)
            - xs.iter().cloned().fold(f64::MAX, f64::min);
        assert!((side - 1.0).abs() < 1e-3, "{side}");
        let step = |k: usize| {
            let (p, q) = (a.row(k), a.row(k + 1));
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
        };
        assert!((step(3) - step(40)).abs() < 2e-3);
    }

    #[test]
    fn still_or_short_recordings_are_refused() {
        let still = Sequence::from_xy(&[[1.0, 2.0]; 5]).unwrap();
        assert!(matches!(
            normalise(&still, 64),
            Err(Error::InvalidParameter {
                name: "sequence",
                ..
            })
        ));
        let one = Sequence::from_xy(&[[1.0, 2.0]]).unwrap();
        assert!(matches!(
            normalise(&one, 64),
            Err(Error::TooShort { len: 1, .. })
        ));
    }
}
