//! Encodings of a trajectory into network units and back, with the data scaler that belongs to
//! the model: callers give and get positions in metres.
//!
//! In every encoding the target of step t is the input of step t + 1, so closed-loop generation
//! is "decode the output to a position, encode that position as the next input".

use serde::{Deserialize, Serialize};

use crate::config::{Activation, Config, Encoding};
use crate::error::{Error, MAX_NETWORK_VALUE, Result, check_finite};
use crate::metrics::rms_of;

/// Affine map of encoded values into the output activation's range: unit = mid + (v - offset) * gain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Scaler {
    pub offset: Vec<f64>,
    pub gain: Vec<f64>,
    pub mid: f64,
}

impl Scaler {
    fn identity(dim: usize) -> Scaler {
        Scaler {
            offset: vec![0.0; dim],
            gain: vec![1.0; dim],
            mid: 0.0,
        }
    }

    pub fn validate(&self, dim: usize) -> Result<()> {
        let ok = self.offset.len() == dim
            && self.gain.len() == dim
            && self.mid.is_finite()
            && self.offset.iter().all(|v| v.is_finite())
            && self.gain.iter().all(|g| g.is_finite() && *g > 0.0);
        if ok {
            Ok(())
        } else {
            Err(Error::ModelFormat(format!(
                "scaler does not fit {dim} coordinates"
            )))
        }
    }
}

/// An encoding plus its fitted scaler.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Codec {
    pub encoding: Encoding,
    pub dim: usize,
    pub scaler: Scaler,
    /// Egocentric heading: weight of the newest step in the running mean of steps.
    pub smoothing: f64,
    /// Egocentric heading over this many steps (0: the running mean instead).
    pub span: usize,
    /// Egocentric running mean with a skip path: the previous heading counts as a step of this
    /// length (metres; see [`skip_turn`]), so the frame's turn is a function of the step alone.
    /// 0: the plain running mean of steps (no skip path; older models).
    #[serde(default)]
    pub frame_step: f64,
}

/// The frame turn of the egocentric skip path, (c, a): with a skip path the heading moves to
/// c·ĥ + a·z in network units (ĥ the last heading, z the step), c = (1 - a) times one RMS step
/// (√2 × the output's half range: the scaler makes each coordinate's RMS one half range), so
/// the previous heading weighs like a typical step, as in a running mean of steady steps. The
/// skip path turns the last step back by the same angle and stays exactly "the same step again".
/// A chord frame (`heading_span`) or no skip path: (0, 1), the frame along the last step.
pub(crate) fn skip_turn(config: &Config) -> (f64, f64) {
    if config.residual && config.heading_span == 0 {
        let (lo, hi) = config.output_activation.target_range();
        let a = config.heading_smoothing;
        ((1.0 - a) * std::f64::consts::SQRT_2 * (hi - lo) / 2.0, a)
    } else {
        (0.0, 1.0)
    }
}

/// What an encoder remembers between observations (no heap use per step).
#[derive(Clone, Debug)]
pub(crate) struct CodecState {
    last: Vec<f64>,
    has_last: bool,
    /// Smoothed direction of travel (not normalised), once a step has moved.
    heading: Option<(f64, f64)>,
    /// The last `span` positions (egocentric with a span), a ring written at `trail_at`.
    trail: Vec<[f64; 2]>,
    trail_len: usize,
    trail_at: usize,
}

impl CodecState {
    /// Takes `step` as the direction of travel if none is known yet, so an egocentric closed loop
    /// started from a single position heads off the way the trained walk did.
    pub fn assume_heading(&mut self, step: &[f64]) {
        if self.heading.is_none() && step.len() >= 2 && (step[0] != 0.0 || step[1] != 0.0) {
            self.heading = Some((step[0], step[1]));
        }
    }
}

impl Codec {
    /// Fits the scaler on the training sequences (each row-major `dim` wide, at least one row).
    pub fn fit(config: &Config, dim: usize, seqs: &[&[f64]]) -> Result<Codec> {
        let (encoding, output, smoothing, span) = (
            config.encoding,
            config.output_activation,
            config.heading_smoothing,
            config.heading_span,
        );
        if encoding == Encoding::Egocentric && dim != 2 {
            return Err(Error::WidthMismatch {
                what: "the egocentric encoding works on ground-plane (x, y) positions".into(),
                expected: 2,
                got: dim,
            });
        }
        let (lo, hi) = output.target_range();
        let (mid, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
        let scaler = match encoding {
            Encoding::Position => {
                let mut min = vec![f64::INFINITY; dim];
                let mut max = vec![f64::NEG_INFINITY; dim];
                for seq in seqs {
                    for row in seq.chunks_exact(dim) {
                        for k in 0..dim {
                            min[k] = min[k].min(row[k]);
                            max[k] = max[k].max(row[k]);
                        }
                    }
                }
                // Halves first: the sum or span of values near ±f64::MAX would overflow (the
                // same bits otherwise, halving being exact).
                let offset = (0..dim).map(|k| min[k] / 2.0 + max[k] / 2.0).collect();
                let gain = (0..dim)
                    .map(|k| half / positive_or_one(max[k] / 2.0 - min[k] / 2.0))
                    .collect();
                Scaler { offset, gain, mid }
            }
            Encoding::Displacement | Encoding::Egocentric => {
                // One gain for all coordinates keeps the egocentric rotation a rotation.
                // Steps in metres with the frame of the plain running mean: the scaler's spread
                // does not depend on the frame, and the frame step needs the scaler first.
                let raw = Codec {
                    encoding,
                    dim,
                    scaler: Scaler::identity(dim),
                    smoothing,
                    span,
                    frame_step: 0.0,
                };
                // Value by value: the order the squares were always summed in.
                let steps = |f: &mut dyn FnMut(&[f64])| {
                    let mut out = vec![0.0; dim];
                    for seq in seqs {
                        let mut st = raw.state();
                        for row in seq.chunks_exact(dim) {
                            raw.encode(&mut st, row, &mut out);
                            out.chunks(1).for_each(&mut *f);
                        }
                    }
                };
                let spread = if output == Activation::Linear {
                    rms_of(steps)
                } else {
                    let mut max_abs = 0.0f64;
                    steps(&mut |v| max_abs = max_abs.max(v[0].abs()));
                    max_abs
                };
                Scaler {
                    offset: vec![0.0; dim],
                    gain: vec![half / positive_or_one(spread); dim],
                    mid,
                }
            }
        };
        if let Some(k) = scaler.gain.iter().position(|g| !g.is_finite()) {
            return Err(Error::NonFinite {
                what: "data scaler (training data spread)".into(),
                index: k,
                dim: 1,
            });
        }
        Ok(Codec::new(config, dim, scaler))
    }

    /// The codec of a config with a known scaler.
    pub fn new(config: &Config, dim: usize, scaler: Scaler) -> Codec {
        let frame_step = match (config.encoding, skip_turn(config)) {
            (Encoding::Egocentric, (c, _)) if c > 0.0 => c / scaler.gain[0],
            _ => 0.0,
        };
        Codec {
            encoding: config.encoding,
            dim,
            scaler,
            smoothing: config.heading_smoothing,
            span: config.heading_span,
            frame_step,
        }
    }

    /// Refuses an observation of the wrong width, non-finite, or whose step overflows the
    /// network's units, before a recogniser takes it.
    pub fn check_observation(&self, st: &CodecState, obs: &[f64]) -> Result<()> {
        if obs.len() != self.dim {
            return Err(Error::WidthMismatch {
                what: "observation".into(),
                expected: self.dim,
                got: obs.len(),
            });
        }
        check_finite("observation", obs)?;
        let what = "observation in network units (step overflows)";
        match self.units_bound(st, obs) {
            b if !b.is_finite() => Err(Error::NonFinite {
                what: what.into(),
                index: 0,
                dim: 1,
            }),
            b if b > MAX_NETWORK_VALUE => Err(Error::OutOfScale {
                what: what.into(),
                index: 0,
                dim: 1,
                value: b,
            }),
            _ => Ok(()),
        }
    }

    /// A fresh encoder state: nothing seen yet.
    pub fn state(&self) -> CodecState {
        CodecState {
            last: vec![0.0; self.dim],
            has_last: false,
            heading: None,
            trail: if self.encoding == Encoding::Egocentric {
                vec![[0.0; 2]; self.span]
            } else {
                Vec::new()
            },
            trail_len: 0,
            trail_at: 0,
        }
    }

    /// A bound on the network units of `x` encoded after the state `st` (infinite for a step
    /// of ~1e308, which overflows).
    fn units_bound(&self, st: &CodecState, x: &[f64]) -> f64 {
        let moved = st.has_last && self.encoding != Encoding::Position;
        let reference = if moved { &st.last } else { &self.scaler.offset };
        let size: f64 = x.iter().zip(reference).map(|(a, b)| (a - b).abs()).sum();
        let gain = self.scaler.gain.iter().fold(0.0f64, |m, g| m.max(*g));
        size * gain + self.scaler.mid.abs()
    }

    /// Encodes the next observed position `x` (metres) into network units `out`.
    #[inline]
    pub fn encode(&self, st: &mut CodecState, x: &[f64], out: &mut [f64]) {
        let sc = &self.scaler;
        match self.encoding {
            Encoding::Position => {
                for k in 0..self.dim {
                    out[k] = sc.mid + (x[k] - sc.offset[k]) * sc.gain[k];
                }
            }
            Encoding::Displacement => {
                for k in 0..self.dim {
                    let d = if st.has_last { x[k] - st.last[k] } else { 0.0 };
                    out[k] = sc.mid + d * sc.gain[k];
                }
            }
            Encoding::Egocentric => {
                let (dx, dy) = if st.has_last {
                    (x[0] - st.last[0], x[1] - st.last[1])
                } else {
                    (0.0, 0.0)
                };
                // Before any heading is known, the step's own direction is the frame, so the encoding
                // never depends on the direction a walk happens to start in.
                let (c, s) = unit(st.heading.unwrap_or((dx, dy)));
                out[0] = sc.mid + (c * dx + s * dy) * sc.gain[0];
                out[1] = sc.mid + (c * dy - s * dx) * sc.gain[1];
                if self.span > 0 {
                    // The chord over `span` steps: a gait cycle long, it cancels the sway exactly.
                    let from = if st.trail_len == 0 {
                        [x[0], x[1]]
                    } else if st.trail_len < self.span {
                        st.trail[0]
                    } else {
                        st.trail[st.trail_at]
                    };
                    let (hx, hy) = (x[0] - from[0], x[1] - from[1]);
                    if hx != 0.0 || hy != 0.0 {
                        st.heading = Some((hx, hy));
                    }
                    st.trail[st.trail_at] = [x[0], x[1]];
                    st.trail_at = (st.trail_at + 1) % self.span;
                    st.trail_len = (st.trail_len + 1).min(self.span);
                } else if dx != 0.0 || dy != 0.0 {
                    let a = self.smoothing;
                    st.heading = Some(match st.heading {
                        Some(h) if self.frame_step > 0.0 => {
                            let (ux, uy) = unit(h);
                            let w = self.frame_step;
                            (w * ux + a * dx, w * uy + a * dy)
                        }
                        Some((hx, hy)) => ((1.0 - a) * hx + a * dx, (1.0 - a) * hy + a * dy),
                        None => (dx, dy),
                    });
                }
            }
        }
        st.last.copy_from_slice(x);
        st.has_last = true;
    }

    /// The next position (metres) that network output `y` predicts, given the state after the
    /// current observation was encoded.
    #[inline]
    pub fn decode(&self, st: &CodecState, y: &[f64], out: &mut [f64]) {
        let sc = &self.scaler;
        match self.encoding {
            Encoding::Position => {
                for k in 0..self.dim {
                    out[k] = (y[k] - sc.mid) / sc.gain[k] + sc.offset[k];
                }
            }
            Encoding::Displacement => {
                for k in 0..self.dim {
                    out[k] = st.last[k] + (y[k] - sc.mid) / sc.gain[k];
                }
            }
            Encoding::Egocentric => {
                let Some(heading) = st.heading else {
                    // No direction of travel known yet: staying put is the honest guess.
                    out.copy_from_slice(&st.last);
                    return;
                };
                let (c, s) = unit(heading);
                let a = (y[0] - sc.mid) / sc.gain[0];
                let b = (y[1] - sc.mid) / sc.gain[1];
                out[0] = st.last[0] + c * a - s * b;
                out[1] = st.last[1] + s * a + c * b;
            }
        }
    }

    /// The first step of a sequence that moves (zeros if none does): where a walk heads off.
    pub fn first_step(&self, seq: &[f64]) -> Vec<f64> {
        let dim = self.dim;
        let rows: Vec<&[f64]> = seq.chunks_exact(dim).collect();
        rows.windows(2)
            .map(|w| {
                w[1].iter()
                    .zip(w[0])
                    .map(|(b, a)| b - a)
                    .collect::<Vec<f64>>()
            })
            .find(|d| d.iter().any(|v| *v != 0.0))
            .unwrap_or_else(|| vec![0.0; dim])
    }

    /// The whole sequence encoded, row-major.
    pub fn encode_all(&self, seq: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; seq.len()];
        self.encode_into(seq, &mut out);
        out
    }

    /// The whole sequence encoded into `out` (as long as `seq`), row-major.
    pub fn encode_into(&self, seq: &[f64], out: &mut [f64]) {
        let mut st = self.state();
        for (row, o) in seq
            .chunks_exact(self.dim)
            .zip(out.chunks_exact_mut(self.dim))
        {
            self.encode(&mut st, row, o);
        }
    }
}

/// The unit vector along (x, y); (1, 0) for the zero vector.
fn unit((x, y): (f64, f64)) -> (f64, f64) {
    let len = x.hypot(y);
    if len > 0.0 {
        (x / len, y / len)
    } else {
        (1.0, 0.0)
    }
}

fn positive_or_one(v: f64) -> f64 {
    if v > 0.0 { v } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(shift: (f64, f64), angle: f64) -> Vec<f64> {
        let (c, s) = (angle.cos(), angle.sin());
        (0..40)
            .flat_map(|t| {
                let (x, y) = (0.01 * t as f64, 0.02 * (0.7 * t as f64).sin());
                [shift.0 + c * x - s * y, shift.1 + s * x + c * y]
            })
            .collect()
    }

    fn cfg(encoding: Encoding, output_activation: Activation) -> Config {
        Config {
            encoding,
            output_activation,
            heading_smoothing: 0.2,
            ..Config::default()
        }
    }

    fn roundtrip(enc: Encoding) -> Codec {
        let data = walk((0.0, 0.0), 0.0);
        let codec = Codec::fit(&cfg(enc, Activation::Linear), 2, &[&data]).unwrap();
        let e = codec.encode_all(&data);
        // Decoding the target units of step t (the encoding of t + 1) gives back position t + 1.
        let mut st = codec.state();
        let mut tmp = [0.0; 2];
        for t in 0..39 {
            codec.encode(&mut st, &data[2 * t..2 * t + 2], &mut tmp);
            let mut next = [0.0; 2];
            codec.decode(&st, &e[2 * (t + 1)..2 * (t + 2)], &mut next);
            if enc == Encoding::Egocentric && t == 0 {
                continue; // no heading is known after one observation
            }
            let err = (next[0] - data[2 * t + 2])
                .abs()
                .max((next[1] - data[2 * t + 3]).abs());
            assert!(
                err < 1e-12,
                "{enc:?} step {t}: {next:?} vs {:?}",
                &data[2 * t + 2..2 * t + 4]
            );
        }
        codec
    }

    #[test]
    fn decode_inverts_encode() {
        for enc in [
            Encoding::Position,
            Encoding::Displacement,
            Encoding::Egocentric,
        ] {
            roundtrip(enc);
        }
    }

    #[test]
    fn invariances() {
        let base = walk((0.0, 0.0), 0.0);
        let codec = roundtrip(Encoding::Displacement);
        let shifted = codec.encode_all(&walk((3.0, -2.0), 0.0));
        let e = codec.encode_all(&base);
        assert!(e.iter().zip(&shifted).all(|(a, b)| (a - b).abs() < 1e-9));
        let ego = roundtrip(Encoding::Egocentric);
        let e = ego.encode_all(&base);
        let turned = ego.encode_all(&walk((1.0, 5.0), 2.0));
        assert!(e.iter().zip(&turned).all(|(a, b)| (a - b).abs() < 1e-9));
        assert!(
            Codec::fit(
                &cfg(Encoding::Egocentric, Activation::Linear),
                3,
                &[&[0.0; 6]]
            )
            .is_err()
        );
    }

    #[test]
    fn a_gait_long_chord_cancels_a_periodic_sway() {
        // Straight course along 30°, swaying ±2 cm sideways with a 25-step period.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let data: Vec<f64> = (0..120)
            .flat_map(|t| {
                let (a, b) = (
                    0.004 * t as f64,
                    0.02 * (std::f64::consts::TAU * t as f64 / 25.0).sin(),
                );
                [c * a - s * b, s * a + c * b]
            })
            .collect();
        let frame_error = |span: usize, smoothing: f64| {
            let config = Config {
                heading_span: span,
                heading_smoothing: smoothing,
                ..cfg(Encoding::Egocentric, Activation::Linear)
            };
            let codec = Codec::fit(&config, 2, &[&data]).unwrap();
            let mut st = codec.state();
            let mut out = [0.0; 2];
            let mut worst = 0.0f64;
            for (t, row) in data.chunks_exact(2).enumerate() {
                codec.encode(&mut st, row, &mut out);
                let (hx, hy) = st.heading.unwrap_or((1.0, 0.0));
                if t >= 25 {
                    worst = worst.max((hy.atan2(hx) - 30f64.to_radians()).abs());
                }
            }
            worst
        };
        let chord = frame_error(25, 1.0);
        let running = frame_error(0, 0.2);
        assert!(chord < 1e-9, "chord frame off by {chord} rad");
        assert!(
            running > 0.2,
            "running mean frame off by only {running} rad"
        );
        // Round trip and rotation invariance hold with a span as well.
        let config = Config {
            heading_span: 7,
            ..cfg(Encoding::Egocentric, Activation::Linear)
        };
        let base = walk((0.0, 0.0), 0.0);
        let codec = Codec::fit(&config, 2, &[&base]).unwrap();
        let turned = codec.encode_all(&walk((1.0, 5.0), 2.0));
        let e = codec.encode_all(&base);
        assert!(e.iter().zip(&turned).all(|(a, b)| (a - b).abs() < 1e-9));
        let mut st = codec.state();
        let mut tmp = [0.0; 2];
        for t in 0..39 {
            codec.encode(&mut st, &base[2 * t..2 * t + 2], &mut tmp);
            if t > 0 {
                let mut next = [0.0; 2];
                codec.decode(&st, &e[2 * (t + 1)..2 * (t + 2)], &mut next);
                assert!(
                    (next[0] - base[2 * t + 2]).abs() + (next[1] - base[2 * t + 3]).abs() < 1e-12
                );
            }
        }
    }

    #[test]
    fn position_scaler_maps_into_output_range() {
        let data = walk((0.0, 0.0), 0.0);
        let codec =
            Codec::fit(&cfg(Encoding::Position, Activation::Logistic), 2, &[&data]).unwrap();
        let e = codec.encode_all(&data);
        let (lo, hi) = e
            .iter()
            .fold((1.0f64, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
        assert!(
            (lo - 0.1).abs() < 1e-12 && (hi - 0.9).abs() < 1e-12,
            "{lo} {hi}"
        );
    }
}
