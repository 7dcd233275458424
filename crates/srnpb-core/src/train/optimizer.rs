//! Weight updates: SGD, momentum, Adam, with optional gradient-norm clipping.

use crate::config::Optimizer;

/// Optimiser state over the flat parameter vector.
#[derive(Clone, Debug)]
pub(crate) struct OptState {
    kind: Optimizer,
    eta: f64,
    clip: Option<f64>,
    m: Vec<f64>,
    v: Vec<f64>,
    steps: i32,
}

impl OptState {
    pub fn new(kind: Optimizer, eta: f64, clip: Option<f64>, n: usize) -> OptState {
        let (m, v) = match kind {
            Optimizer::Sgd => (Vec::new(), Vec::new()),
            Optimizer::Momentum { .. } => (vec![0.0; n], Vec::new()),
            Optimizer::Adam { .. } => (vec![0.0; n], vec![0.0; n]),
        };
        OptState {
            kind,
            eta,
            clip,
            m,
            v,
            steps: 0,
        }
    }

    /// One descent step on `params` with gradient `grad` (clipped in place if needed).
    pub fn step(&mut self, params: &mut [f64], grad: &mut [f64]) {
        if let Some(limit) = self.clip {
            let norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
            if norm > limit {
                let f = limit / norm;
                grad.iter_mut().for_each(|g| *g *= f);
            }
        }
        let eta = self.eta;
        match self.kind {
            Optimizer::Sgd => params
                .iter_mut()
                .zip(grad.iter())
                .for_each(|(w, g)| *w -= eta * g),
            Optimizer::Momentum { beta } => {
                for ((w, g), m) in params.iter_mut().zip(grad.iter()).zip(self.m.iter_mut()) {
                    *m = beta * *m + g;
                    *w -= eta * *m;
                }
            }
            Optimizer::Adam { beta1, beta2, eps } => {
                self.steps = self.steps.saturating_add(1);
                let c1 = 1.0 - beta1.powi(self.steps);
                let c2 = 1.0 - beta2.powi(self.steps);
                for (((w, g), m), v) in params
                    .iter_mut()
                    .zip(grad.iter())
                    .zip(self.m.iter_mut())
                    .zip(self.v.iter_mut())
                {
                    *m = beta1 * *m + (1.0 - beta1) * g;
                    *v = beta2 * *v + (1.0 - beta2) * g * g;
                    *w -= eta * (*m / c1) / ((*v / c2).sqrt() + eps);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each optimiser minimises f(w) = Σ (w_i - i)² from zero.
    #[test]
    fn optimisers_descend() {
        for kind in [
            Optimizer::Sgd,
            Optimizer::Momentum { beta: 0.9 },
            Optimizer::Adam {
                beta1: 0.9,
                beta2: 0.999,
                eps: 1e-8,
            },
        ] {
            let mut opt = OptState::new(kind, 0.05, None, 3);
            let mut w = [0.0; 3];
            for _ in 0..2000 {
                let mut g: Vec<f64> = w
                    .iter()
                    .enumerate()
                    .map(|(i, w)| 2.0 * (w - i as f64))
                    .collect();
                opt.step(&mut w, &mut g);
            }
            assert!(
                w.iter()
                    .enumerate()
                    .all(|(i, w)| (w - i as f64).abs() < 1e-3),
                "{kind:?}: {w:?}"
            );
        }
    }

    #[test]
    fn clipping_limits_the_step() {
        let mut opt = OptState::new(Optimizer::Sgd, 1.0, Some(1.0), 2);
        let mut w = [0.0; 2];
        let mut g = [30.0, 40.0];
        opt.step(&mut w, &mut g);
        assert!(
            (w[0] + 0.6).abs() < 1e-15 && (w[1] + 0.8).abs() < 1e-15,
            "{w:?}"
        );
    }
}
