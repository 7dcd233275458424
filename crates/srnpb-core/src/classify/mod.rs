//! Whole-recording classification by the shape network: which trained pattern a finished
//! recording is, from how well the network regenerates it.

mod shape;

pub use shape::{POINTS, normalise};
pub(crate) use shape::{ShapeNet, train_shape};

use crate::cancel::Cancel;
use crate::error::Result;
use crate::metrics::argmin;
use crate::net::Workspace;
use crate::sequence::Sequence;
use crate::srnpb::Srnpb;

/// What [`crate::Model::classify`] decided about one recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Classification {
    /// The label whose pattern regenerates the recording best.
    pub label: String,
    /// One weight per label of [`crate::Model::labels`], in that order, summing to one.
    pub confidence: Vec<f64>,
    /// The label's PB outputs in the first shape network (each network has its own PB space).
    pub pb: Vec<f64>,
    /// Mean squared closed-loop error of the label's regeneration, averaged over the shape
    /// networks, in normalised units (the recording resampled, centred and divided by its
    /// larger bounding-box side).
    pub error: f64,
}

/// Closed-loop runs of a shape network on preallocated buffers.
pub(crate) struct Fitter<'a> {
    net: &'a Srnpb,
    ws: Workspace,
    c0: Vec<f64>,
    units: Vec<f64>,
}

impl<'a> Fitter<'a> {
    pub fn new(net: &'a Srnpb) -> Fitter<'a> {
        let shape = net.net.shape;
        Fitter {
            net,
            ws: Workspace::new(&shape, 1),
            c0: vec![0.0; shape.n_c],
            units: Vec::new(),
        }
    }

    /// Encodes a normalised recording (at least two rows) as the one to regenerate.
    fn load(&mut self, shape: &Sequence) {
        self.units = self.net.codec.encode_all(shape.as_slice());
        let steps = shape.len() - 1;
        if self.ws.z.len() < steps * self.net.net.shape.n_z() {
            self.ws = Workspace::new(&self.net.net.shape, steps);
        }
    }

    /// Mean squared error of the loaded recording regenerated in closed loop from its first
    /// point with PB outputs `p`: the network sees nothing of the recording but where it starts.
    fn regenerate(&mut self, p: &[f64]) -> f64 {
        let dim = self.net.dim();
        let steps = self.units.len() / dim - 1;
        let net = &self.net.net;
        net.forward_closed(&mut self.ws, &self.units, steps, 1, p, &self.c0);
        let mut sse = 0.0;
        for t in 0..steps {
            let out = self.ws.out(&net.shape, t);
            let tgt = &self.units[(t + 1) * dim..(t + 2) * dim];
            sse += out
                .iter()
                .zip(tgt)
                .map(|(o, y)| (o - y) * (o - y))
                .sum::<f64>();
        }
        sse / (steps * dim) as f64
    }

    /// The regeneration error of a normalised recording under the PB of label index `label`.
    pub fn error(&mut self, shape: &Sequence, label: usize) -> f64 {
        self.load(shape);
        self.regenerate(&self.net.pb_p[label])
    }
}

impl ShapeNet {
    /// The trained label of `labels` (the parent model's) a whole recording is: see
    /// [`crate::Model::classify`]; `also`, another expert's probability of each label, weighs
    /// in as a factor of the confidence.
    pub(crate) fn classify(
        &self,
        labels: &[String],
        seq: &Sequence,
        also: Option<&[f64]>,
        cancel: &Cancel,
    ) -> Result<Classification> {
        let norm = normalise(seq, self.points)?;
        // Each member's errors over its own scale, averaged: the members agree on the shapes
        // and differ in what their starts left them, which the average cancels.
        let k = labels.len();
        let (mut score, mut errors) = (vec![0.0; k], vec![0.0; k]);
        for m in &self.members {
            let mut fitter = Fitter::new(&m.net);
            fitter.load(&norm);
            for (l, p) in m.net.pb_p.iter().enumerate() {
                cancel.check()?;
                let e = fitter.regenerate(p);
                score[l] += e / m.temperature;
                errors[l] += e;
            }
        }
        let n = self.members.len() as f64;
        if let Some(p) = also {
            // The confidence is a softmax of -score / n: a factor p is a term -n ln p.
            score
                .iter_mut()
                .zip(p)
                .for_each(|(s, p)| *s -= n * p.max(f64::MIN_POSITIVE).ln());
        }
        let (label, best) = argmin(&score);
        let mut confidence: Vec<f64> = score.iter().map(|s| (-(s - best) / n).exp()).collect();
        let sum: f64 = confidence.iter().sum();
        confidence.iter_mut().for_each(|c| *c /= sum);
        Ok(Classification {
            label: labels[label].clone(),
            confidence,
            pb: self.members[0].net.pb_p[label].clone(),
            error: errors[label] / n,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::train::Control;

    #[test]
    fn another_experts_probabilities_multiply_the_confidence() {
        let stroke = |bend: f64| {
            let rows: Vec<[f64; 2]> = (0..40)
                .map(|t| {
                    let a = bend * t as f64 / 39.0;
                    [t as f64 + 5.0 * a.sin(), 10.0 * (1.0 - a.cos())]
                })
                .collect();
            Sequence::from_xy(&rows).unwrap()
        };
        let labels = vec!["line".to_string(), "bend".to_string()];
        let data = vec![
            (labels[0].clone(), stroke(0.0)),
            (labels[1].clone(), stroke(2.5)),
        ];
        let config = Config {
            epochs: 30,
            ..Config::default()
        };
        let shape = train_shape(&data, &labels, &config, 1, &mut |_| Control::Continue)
            .unwrap()
            .unwrap();
        let seq = stroke(1.0);
        let alone = shape.classify(&labels, &seq, None, &Cancel::NEVER).unwrap();
        let even = shape
            .classify(&labels, &seq, Some(&[0.5, 0.5]), &Cancel::NEVER)
            .unwrap();
        assert_eq!(alone.label, even.label);
        for (a, b) in alone.confidence.iter().zip(&even.confidence) {
            assert!((a - b).abs() < 1e-12, "{alone:?} {even:?}");
        }
        // The other label, a thousand times as likely to the other expert.
        let other = 1 - labels.iter().position(|l| *l == alone.label).unwrap();
        let mut p = [0.001; 2];
        p[other] = 0.999;
        let both = shape
            .classify(&labels, &seq, Some(&p), &Cancel::NEVER)
            .unwrap();
        let ratio = |c: &[f64]| c[other] / c[1 - other];
        let want = ratio(&alone.confidence) * 999.0;
        assert!(
            (ratio(&both.confidence) / want - 1.0).abs() < 1e-9,
            "{alone:?} {both:?}"
        );
        assert_eq!(both.label == labels[other], want > 1.0);
    }
}
