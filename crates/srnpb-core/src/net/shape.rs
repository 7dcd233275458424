//! The network's layer sizes and the fixed input -> output path of the skip connection.

use crate::config::{Activation, Architecture, Config, Encoding};

/// Layer sizes and activations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Shape {
    pub n_in: usize,
    pub n_h: usize,
    pub n_c: usize,
    pub n_pb: usize,
    pub n_out: usize,
    pub rnnpb: bool,
    pub hidden: Activation,
    pub out: Activation,
    pub squash: Activation,
    /// What the output adds to the layer's own answer ([`Config::residual`]).
    pub skip: Skip,
}

/// The fixed input -> output path of [`Config::residual`]: out = keep(z) + V h + b, so a silent
/// network predicts the encoding's "keep going" and learns only the correction to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Skip {
    /// No path: the paper's network.
    None,
    /// Displacement: keep(z) = z, the same step again.
    Step,
    /// Egocentric: keep(z) = the last step z seen from the frame the output is decoded in, i.e.
    /// z turned back by the frame's turn atan2(a z₁, c + a z₀) (the encoder's heading update,
    /// [`crate::encoding::skip_turn`]): the same step again, constant velocity exactly, at
    /// any heading smoothing. With a = 1 (c = 0) it is (|z|, 0).
    Turn {
        /// Weight of the previous heading, (1 - a) times one RMS step in network units.
        c: f64,
        /// Weight of the new step (`heading_smoothing`).
        a: f64,
    },
}

impl Skip {
    /// Adds keep(z) to the layer's answer `o`.
    #[inline(always)]
    pub fn add(self, z: &[f64], o: &mut [f64]) {
        match self {
            Skip::None => {}
            Skip::Step => o.iter_mut().zip(z).for_each(|(a, b)| *a += b),
            Skip::Turn { c, a } => {
                let k = turn_keep(c, a, z[0], z[1]);
                o[0] += k.0;
                o[1] += k.1;
            }
        }
    }

    /// Whether the path adds anything (only then is keep(z) worth precomputing).
    pub fn is_some(self) -> bool {
        self != Skip::None
    }

    /// keep(z) into `k` (n_out wide; zeros for [`Skip::None`]): what [`Skip::add`] adds.
    pub fn keep(self, z: &[f64], k: &mut [f64]) {
        match self {
            Skip::None => k.fill(0.0),
            Skip::Step => k.copy_from_slice(&z[..k.len()]),
            Skip::Turn { c, a } => (k[0], k[1]) = turn_keep(c, a, z[0], z[1]),
        }
    }

    /// Adds ∂E/∂z through the path, given ∂E/∂out `g`, to `dz`.
    #[inline(always)]
    pub(crate) fn back(self, z: &[f64], g: &[f64], dz: &mut [f64]) {
        match self {
            Skip::None => {}
            Skip::Step => dz.iter_mut().zip(g).for_each(|(a, b)| *a += b),
            Skip::Turn { c, a } => {
                let (z0, z1) = (z[0], z[1]);
                // keep = (N0, N1) / r with N0 = c z0 + a|z|², N1 = c z1, r = |(c + a z0, a z1)|.
                let (u, v) = (c + a * z0, a * z1);
                let r2 = u * u + v * v;
                if r2 > 0.0 {
                    let r = r2.sqrt();
                    let (k0, k1) = turn_keep(c, a, z0, z1);
                    // ∂r/∂z = a (u, v) / r, so ∂k/∂z_j = ∂N/∂z_j / r - k a (u, v)_j / r².
                    let (ru, rv) = (a * u / r2, a * v / r2);
                    let d00 = (c + 2.0 * a * z0) / r - k0 * ru;
                    let d01 = 2.0 * a * z1 / r - k0 * rv;
                    let d10 = -k1 * ru;
                    let d11 = c / r - k1 * rv;
                    dz[0] += g[0] * d00 + g[1] * d10;
                    dz[1] += g[0] * d01 + g[1] * d11;
                }
            }
        }
    }
}

/// keep(z) of [`Skip::Turn`]; zero where the turn is undefined (r = 0: no step, a = 1).
#[inline(always)]
fn turn_keep(c: f64, a: f64, z0: f64, z1: f64) -> (f64, f64) {
    let (u, v) = (c + a * z0, a * z1);
    let r = u.hypot(v);
    if r > 0.0 {
        ((c * z0 + a * (z0 * z0 + z1 * z1)) / r, c * z1 / r)
    } else {
        (0.0, 0.0)
    }
}

impl Shape {
    /// The shape a config gives for `dim`-wide encoded data.
    pub fn new(config: &Config, dim: usize) -> Shape {
        Shape {
            n_in: dim,
            n_h: config.hidden,
            n_c: config.context_units(),
            n_pb: config.pb,
            n_out: dim,
            rnnpb: matches!(config.architecture, Architecture::Rnnpb { .. }),
            hidden: config.hidden_activation,
            out: config.output_activation,
            squash: config.pb_squash,
            skip: match (config.residual, config.encoding) {
                (false, _) => Skip::None,
                (true, Encoding::Egocentric) => {
                    let (c, a) = crate::encoding::skip_turn(config);
                    Skip::Turn { c, a }
                }
                (true, _) => Skip::Step,
            },
        }
    }
    /// Per-step inputs: [input | context].
    pub fn n_z(&self) -> usize {
        self.n_in + self.n_c
    }
    /// Row length of W: [input | context | pb].
    pub fn n_zf(&self) -> usize {
        self.n_z() + self.n_pb
    }
    /// Output layer width (RNNPB adds its context units).
    pub fn n_ot(&self) -> usize {
        self.n_out + if self.rnnpb { self.n_c } else { 0 }
    }
    pub fn bh_off(&self) -> usize {
        self.n_h * self.n_zf()
    }
    pub fn v_off(&self) -> usize {
        self.bh_off() + self.n_h
    }
    pub fn bo_off(&self) -> usize {
        self.v_off() + self.n_ot() * self.n_h
    }
    pub fn n_params(&self) -> usize {
        self.bo_off() + self.n_ot()
    }
    /// Stored width of a hidden-unit vector: n_h rounded up to whole eight-lane blocks.
    pub fn hp(&self) -> usize {
        self.n_h.div_ceil(8) * 8
    }
    /// Stored width of a context vector (the same as [`Shape::hp`] for the SRNPB).
    pub fn cp(&self) -> usize {
        self.n_c.div_ceil(8) * 8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_skip_path_from_an_absolute_position_is_the_same_place_again() {
        let position = Config {
            encoding: Encoding::Position,
            ..Config::default()
        };
        assert_eq!(Shape::new(&position, 2).skip, Skip::Step);
    }
}
