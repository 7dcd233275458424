//! The SRNPB / RNNPB network: parameter layout, forward pass (teacher-forced or closed-loop),
//! exact BPTT and the forward-mode PB Jacobian used by recognition.
//!
//! All parameters live in one flat vector `[W | b_h | V | b_o]` so optimisers and clipping see one
//! slice. `W` (hidden × [input | context | pb]) is row-major; padded copies serve the passes:
//! hidden-unit vectors are stored [`Shape::hp`] wide (a multiple of eight, zeros past the last
//! unit), so every matrix-vector product runs along whole vector registers with no scalar tail,
//! and the common widths (8 to 32, and 64) get kernels with the width known at compile time.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::kernels::{
    self, Arith, Fused, Level, Plain, axpy, copy_short, dot, gemv_cols, gemv_fixed, gemv_rows,
    gemv_stripes, put,
};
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
    fn add(self, z: &[f64], o: &mut [f64]) {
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

/// Buffers for one sequence (or window) of up to `cap` steps; reused, never reallocated per step.
#[derive(Clone, Debug)]
pub(crate) struct Workspace {
    cap: usize,
    /// Per-step [input | context], T × n_z.
    pub z: Vec<f64>,
    /// Hidden outputs, T × hp (zero-weighted padding past n_h).
    pub h: Vec<f64>,
    /// Output layer after activation, T × n_ot.
    pub o: Vec<f64>,
    /// First step whose input was the previous step's output (>= T: teacher-forced throughout);
    /// set by the forward pass so the backward pass differentiates the same loop.
    free: usize,
    da: Vec<f64>,
    dout: Vec<f64>,
    b_eff: Vec<f64>,
    /// ∂E/∂(fed-back input) of the step after the current one in BPTT.
    dz_in: Vec<f64>,
    /// ∂E/∂context of the step after the current one in BPTT, cp wide.
    dctx: Vec<f64>,
    sum_da: Vec<f64>,
    tan_ctx: Vec<f64>,
    tan_h: Vec<f64>,
    tan_o: Vec<f64>,
    tan_base: Vec<f64>,
    slope_o: Vec<f64>,
    /// ∂E/∂out of the current step, kept for the skip path.
    g: Vec<f64>,
}

impl Workspace {
    pub fn new(s: &Shape, cap: usize) -> Workspace {
        let cap = cap.max(1);
        Workspace {
            cap,
            z: vec![0.0; cap * s.n_z()],
            h: vec![0.0; cap * s.hp()],
            o: vec![0.0; cap * s.n_ot()],
            free: usize::MAX,
            da: vec![0.0; cap * s.hp()],
            dout: vec![0.0; cap * s.n_ot()],
            b_eff: vec![0.0; s.hp()],
            dz_in: vec![0.0; s.n_in],
            dctx: vec![0.0; s.cp()],
            sum_da: vec![0.0; s.hp()],
            tan_ctx: vec![0.0; s.n_pb * s.cp()],
            tan_h: vec![0.0; s.n_pb * s.hp()],
            tan_o: vec![0.0; s.n_pb * s.n_ot()],
            tan_base: vec![0.0; s.n_pb * s.hp()],
            slope_o: vec![0.0; s.n_ot()],
            g: vec![0.0; s.n_out],
        }
    }

    /// The context produced at step t (fed into step t + 1).
    pub fn ctx_out<'a>(&'a self, s: &Shape, t: usize) -> &'a [f64] {
        if s.rnnpb {
            let n_ot = s.n_ot();
            &self.o[t * n_ot + s.n_out..(t + 1) * n_ot]
        } else {
            let hp = s.hp();
            &self.h[t * hp..t * hp + s.n_h]
        }
    }

    /// The prediction (output units) of step t.
    pub fn out<'a>(&'a self, s: &Shape, t: usize) -> &'a [f64] {
        let n_ot = s.n_ot();
        &self.o[t * n_ot..t * n_ot + s.n_out]
    }
}

/// Weights plus the derived padded copies; `level` selects the kernel flavour.
#[derive(Clone, Debug)]
pub(crate) struct Net {
    pub shape: Shape,
    params: Vec<f64>,
    /// W column-major, each column hp long: n_zf × hp.
    wt: Vec<f64>,
    /// The context block of W row-major, each row cp long: n_h × cp.
    wc: Vec<f64>,
    /// V row-major, each row hp long: n_ot × hp.
    vp: Vec<f64>,
    level: Level,
}

/// Runs `$impl_fn` with the hidden width as a constant when it is a common one, on the widest
/// vector unit the CPU has (the same operations in the same order on each, so AVX2 and AVX-512
/// give the same bits).
macro_rules! dispatch {
    ($self:ident, $impl_fn:ident, ($($arg:ident),*)) => {{
        match $self.shape.hp() {
            8 => dispatch!(@level $self, $impl_fn, 8, ($($arg),*)),
            16 => dispatch!(@level $self, $impl_fn, 16, ($($arg),*)),
            24 => dispatch!(@level $self, $impl_fn, 24, ($($arg),*)),
            32 => dispatch!(@level $self, $impl_fn, 32, ($($arg),*)),
            64 => dispatch!(@level $self, $impl_fn, 64, ($($arg),*)),
            _ => dispatch!(@level $self, $impl_fn, 0, ($($arg),*)),
        }
    }};
    (@level $self:ident, $impl_fn:ident, $hp:literal, ($($arg:ident),*)) => {{
        match $self.level {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the level was detected on this CPU at construction. The closures are
            // inlined by force: left to cost, only fat LTO inlined them, and any other build
            // (cargo test, a user's release without LTO) ran the kernels without the wrapper's
            // target features, every FMA a libm call (9x slower).
            Level::Avx512 => unsafe {
                kernels::on_avx512(#[inline(always)] || $self.$impl_fn::<Fused, $hp>($($arg),*))
            },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            Level::Avx2 => unsafe {
                kernels::on_avx2(#[inline(always)] || $self.$impl_fn::<Fused, $hp>($($arg),*))
            },
            _ => $self.$impl_fn::<Plain, $hp>($($arg),*),
        }
    }};
}

impl Net {
    /// A network with seeded uniform weights (±init_scale/sqrt(fan-in)) and zero biases; with a
    /// skip path the output weights start at zero, so the untrained network keeps going.
    pub fn init(shape: Shape, init_scale: f64, seed: u64) -> Net {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut params = vec![0.0; shape.n_params()];
        let w_lim = init_scale / (shape.n_zf() as f64).sqrt();
        for w in &mut params[..shape.bh_off()] {
            *w = rng.random_range(-w_lim..w_lim);
        }
        let v_lim = init_scale / (shape.n_h as f64).sqrt();
        for v in &mut params[shape.v_off()..shape.bo_off()] {
            let w = rng.random_range(-v_lim..v_lim);
            *v = if shape.skip == Skip::None { w } else { 0.0 };
        }
        Net::from_params(shape, params)
    }

    /// A network from a flat parameter vector of the right length.
    pub fn from_params(shape: Shape, params: Vec<f64>) -> Net {
        assert_eq!(params.len(), shape.n_params(), "parameter vector length");
        let mut net = Net {
            shape,
            params,
            wt: vec![0.0; shape.n_zf() * shape.hp()],
            wc: vec![0.0; shape.n_h * shape.cp()],
            vp: vec![0.0; shape.n_ot() * shape.hp()],
            level: kernels::level(),
        };
        net.sync();
        net
    }

    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// Mutable parameters; call [`Net::sync`] after changing them.
    pub fn params_mut(&mut self) -> &mut [f64] {
        &mut self.params
    }

    /// Rebuilds the padded copies of W and V after the parameters changed.
    pub fn sync(&mut self) {
        let s = self.shape;
        let (n_h, n_zf, n_in, hp, cp) = (s.n_h, s.n_zf(), s.n_in, s.hp(), s.cp());
        for i in 0..n_h {
            for j in 0..n_zf {
                self.wt[j * hp + i] = self.params[i * n_zf + j];
            }
            for j in 0..s.n_c {
                self.wc[i * cp + j] = self.params[i * n_zf + n_in + j];
            }
        }
        let v = &self.params[s.v_off()..s.bo_off()];
        for k in 0..s.n_ot() {
            self.vp[k * hp..k * hp + n_h].copy_from_slice(&v[k * n_h..(k + 1) * n_h]);
        }
    }

    /// The kernel flavour this network runs.
    pub fn level(&self) -> Level {
        self.level
    }

    /// Pins the kernel flavour (tests compare flavours on one CPU).
    #[cfg(test)]
    pub fn set_level(&mut self, level: Level) {
        self.level = level;
    }

    /// p = squash(u).
    pub fn squash(&self, u: &[f64], p: &mut [f64]) {
        for (pk, uk) in p.iter_mut().zip(u) {
            *pk = self.shape.squash.eval::<Plain>(*uk);
        }
    }

    /// Teacher-forced forward pass over `n` steps of `inputs` (n × n_in) with PB outputs `p`,
    /// starting from context `c0`.
    pub fn forward(&self, ws: &mut Workspace, inputs: &[f64], n: usize, p: &[f64], c0: &[f64]) {
        self.forward_closed(ws, inputs, n, n, p, c0)
    }

    /// [`Net::forward`] with the skip path's keep(z) of each input row given (`keeps`, n × n_out,
    /// from [`Skip::keep`]): a sliding window computes each row's turn (a `hypot`) once instead
    /// of in every pass the row is in. The same bits as `forward`, which empty `keeps` runs.
    pub fn forward_kept(
        &self,
        ws: &mut Workspace,
        inputs: &[f64],
        keeps: &[f64],
        n: usize,
        p: &[f64],
        c0: &[f64],
    ) {
        self.forward_closed_kept(ws, inputs, keeps, n, n, p, c0)
    }

    /// [`Net::forward`] whose steps from `free` on (never step 0) take the previous step's
    /// output as their input instead of `inputs`: the closed loop of generation, in network units.
    pub fn forward_closed(
        &self,
        ws: &mut Workspace,
        inputs: &[f64],
        n: usize,
        free: usize,
        p: &[f64],
        c0: &[f64],
    ) {
        self.forward_closed_kept(ws, inputs, &[], n, free, p, c0)
    }

    /// [`Net::forward_closed`] with the keeps of the teacher-forced steps given, as
    /// [`Net::forward_kept`] takes them (rows from `free` on are the outputs: theirs are computed).
    #[allow(clippy::too_many_arguments)] // the pass's inputs and outputs, all needed
    pub fn forward_closed_kept(
        &self,
        ws: &mut Workspace,
        inputs: &[f64],
        keeps: &[f64],
        n: usize,
        free: usize,
        p: &[f64],
        c0: &[f64],
    ) {
        let s = &self.shape;
        assert!(free >= n || s.n_in == s.n_out);
        let keeps = (!keeps.is_empty()).then_some(keeps);
        assert!(keeps.is_none_or(|k| s.skip.is_some() && k.len() >= n.min(free.max(1)) * s.n_out));
        dispatch!(self, forward_impl, (ws, inputs, keeps, n, free, p, c0))
    }

    /// Sum of squared errors against `targets` (n × n_out) and its exact gradient by BPTT, after
    /// [`Net::forward`] or [`Net::forward_closed`] over the same steps (through the fed-back
    /// outputs too); the first `skip` steps only warm up the context and carry no error. `du`
    /// receives ∂E/∂u (u: PB internal values); `grad`, if given, receives ∂E/∂params
    /// (overwritten).
    #[allow(clippy::too_many_arguments)] // the pass's inputs and outputs, all needed
    pub fn backward(
        &self,
        ws: &mut Workspace,
        targets: &[f64],
        n: usize,
        skip: usize,
        p: &[f64],
        du: &mut [f64],
        grad: Option<&mut [f64]>,
    ) -> f64 {
        dispatch!(self, backward_impl, (ws, targets, n, skip, p, du, grad))
    }

    /// After [`Net::forward`]: JᵀJ (n_pb × n_pb) and Jᵀe of the outputs with respect to the PB
    /// internal values u, by forward-mode differentiation (the start context `c0` held fixed).
    /// Errors count from step `skip` on. Returns the sum of squared errors.
    #[allow(clippy::too_many_arguments)] // the pass's inputs and outputs, all needed
    pub fn pb_normal_equations(
        &self,
        ws: &mut Workspace,
        targets: &[f64],
        n: usize,
        skip: usize,
        p: &[f64],
        jtj: &mut [f64],
        jte: &mut [f64],
    ) -> f64 {
        dispatch!(self, normal_impl, (ws, targets, n, skip, p, jtj, jte))
    }

    /// [`Net::forward_kept`] over `n` steps and then [`Net::pb_normal_equations`], in one pass
    /// with the same bits: each step's hidden product and the PB tangents' products run in one
    /// loop over the context weights ([`gemv_cols`]), so their chains overlap. RNNPBs, more than
    /// [`FUSED_PB`] PB units and hidden layers not kept in registers take the two passes.
    #[allow(clippy::too_many_arguments)] // both passes' inputs and outputs
    pub fn forward_normal_equations(
        &self,
        ws: &mut Workspace,
        inputs: &[f64],
        keeps: &[f64],
        n: usize,
        skip: usize,
        p: &[f64],
        c0: &[f64],
        targets: &[f64],
        jtj: &mut [f64],
        jte: &mut [f64],
    ) -> f64 {
        let s = &self.shape;
        if s.rnnpb || s.n_pb > FUSED_PB || !in_registers(s.hp()) || n == 0 {
            self.forward_kept(ws, inputs, keeps, n, p, c0);
            return self.pb_normal_equations(ws, targets, n, skip, p, jtj, jte);
        }
        let keeps = (!keeps.is_empty()).then_some(keeps);
        assert!(keeps.is_none_or(|k| s.skip.is_some() && k.len() >= n * s.n_out));
        dispatch!(
            self,
            forward_normal_impl,
            (ws, inputs, keeps, c0, p, n, skip, targets, jtj, jte)
        )
    }

    /// b_h + W_pb p: the PB's contribution is constant over a sequence, so it joins the bias once.
    #[inline(always)]
    pub(crate) fn effective_bias<M: Arith>(&self, b_eff: &mut [f64], p: &[f64], hp: usize) {
        let s = &self.shape;
        b_eff[..s.n_h].copy_from_slice(&self.params[s.bh_off()..s.v_off()]);
        b_eff[s.n_h..].fill(0.0);
        gemv_rows::<M>(&mut b_eff[..hp], p, &self.wt[s.n_z() * hp..], hp);
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the pass's inputs and outputs, all needed
    fn forward_impl<M: Arith, const HP: usize>(
        &self,
        ws: &mut Workspace,
        inputs: &[f64],
        keeps: Option<&[f64]>,
        n: usize,
        free: usize,
        p: &[f64],
        c0: &[f64],
    ) {
        let s = self.shape;
        let (n_in, n_h, n_c, n_z, n_ot, n_out) = (s.n_in, s.n_h, s.n_c, s.n_z(), s.n_ot(), s.n_out);
        assert!(n <= ws.cap && inputs.len() >= n * n_in && c0.len() == n_c && p.len() == s.n_pb);
        let hp = if HP > 0 { HP } else { s.hp() };
        debug_assert_eq!(hp, s.hp());
        self.effective_bias::<M>(&mut ws.b_eff, p, hp);
        let b_eff = &ws.b_eff[..hp];
        let wt_z = &self.wt[..n_z * hp];
        ws.free = free.max(1);
        for t in 0..n {
            let z = &mut ws.z[t * n_z..(t + 1) * n_z];
            if t >= ws.free {
                copy_short::<4>(z, &ws.o[(t - 1) * n_ot..(t - 1) * n_ot + n_in]);
            } else {
                copy_short::<4>(z, &inputs[t * n_in..(t + 1) * n_in]);
            }
            let ctx = &mut z[n_in..];
            if t == 0 {
                ctx.copy_from_slice(c0);
            } else if s.rnnpb {
                ctx.copy_from_slice(&ws.o[(t - 1) * n_ot + n_out..t * n_ot]);
            } else {
                copy_short::<HP>(ctx, &ws.h[(t - 1) * hp..(t - 1) * hp + n_h]);
            }
            let h = &mut ws.h[t * hp..(t + 1) * hp];
            if in_registers(HP) {
                let init: &[f64; HP] = b_eff.try_into().expect("HP lanes");
                let mut a = gemv_fixed::<M, HP>(*init, z, wt_z);
                s.hidden.apply::<M>(&mut a);
                put(h, a);
            } else {
                gemv_stripes::<M>(h, Some(b_eff), z, wt_z, hp);
                s.hidden.apply::<M>(h);
            }
            let keep = keeps
                .filter(|_| t < ws.free)
                .map(|k| &k[t * n_out..(t + 1) * n_out]);
            self.output_step::<M>(
                &mut ws.o[t * n_ot..(t + 1) * n_ot],
                &ws.h[t * hp..t * hp + n_h],
                &ws.z[t * n_z..t * n_z + n_in],
                keep,
            );
        }
    }

    /// Each output's f'(o) from the outputs `o` (n_ot).
    #[inline(always)]
    fn output_slopes(&self, slope: &mut [f64], o: &[f64]) {
        let s = &self.shape;
        for (m, (slope, om)) in slope.iter_mut().zip(o).enumerate() {
            *slope = if m < s.n_out {
                s.out.slope(*om)
            } else {
                s.hidden.slope(*om)
            };
        }
    }

    /// The outputs' tangents `to` (n_ot) from the hidden layer's `th` (n_h) and the outputs'
    /// slopes.
    #[inline(always)]
    fn output_tangent<M: Arith>(&self, to: &mut [f64], th: &[f64], slope: &[f64]) {
        let hp = self.shape.hp();
        for (m, (t, sl)) in to.iter_mut().zip(slope).enumerate() {
            *t = dot::<M>(&self.vp[m * hp..m * hp + th.len()], th) * sl;
        }
    }

    /// One step's output layer from its hidden outputs `h` (n_h) into `o` (n_ot), plus the skip
    /// path: `keep` if given, else keep(z_in) from the step's input.
    #[inline(always)]
    fn output_step<M: Arith>(&self, o: &mut [f64], h: &[f64], z_in: &[f64], keep: Option<&[f64]>) {
        let s = &self.shape;
        let (hp, n_out) = (s.hp(), s.n_out);
        let b_o = &self.params[s.bo_off()..];
        for (k, ok) in o.iter_mut().enumerate() {
            // Over the n_h units only: the same sums, in the same order, as unpadded rows.
            *ok = b_o[k] + dot::<M>(&self.vp[k * hp..k * hp + h.len()], h);
        }
        s.out.apply::<M>(&mut o[..n_out]);
        s.hidden.apply::<M>(&mut o[n_out..]);
        match keep {
            Some(k) => o[..n_out].iter_mut().zip(k).for_each(|(o, k)| *o += k),
            None => s.skip.add(z_in, &mut o[..n_out]),
        }
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn backward_impl<M: Arith, const HP: usize>(
        &self,
        ws: &mut Workspace,
        targets: &[f64],
        n: usize,
        skip: usize,
        p: &[f64],
        du: &mut [f64],
        grad: Option<&mut [f64]>,
    ) -> f64 {
        let s = self.shape;
        let (n_h, n_c, n_z, n_ot, n_out, n_zf) =
            (s.n_h, s.n_c, s.n_z(), s.n_ot(), s.n_out, s.n_zf());
        assert!(n <= ws.cap && targets.len() >= n * n_out && du.len() == s.n_pb);
        let hp = if HP > 0 { HP } else { s.hp() };
        let cp = s.cp();
        debug_assert_eq!(hp, s.hp());
        let v = &self.vp[..n_ot * hp];
        let wc = &self.wc[..n_h * cp];
        let free = ws.free;
        let mut sse = 0.0;
        ws.dz_in.fill(0.0);
        ws.dctx.fill(0.0);
        ws.sum_da.fill(0.0);
        let sum_da = &mut ws.sum_da[..hp];
        for t in (0..n).rev() {
            let o = &ws.o[t * n_ot..(t + 1) * n_ot];
            let dout = &mut ws.dout[t * n_ot..(t + 1) * n_ot];
            let tgt = &targets[t * n_out..(t + 1) * n_out];
            if t < skip {
                dout[..n_out].fill(0.0);
            } else {
                for k in 0..n_out {
                    let e = o[k] - tgt[k];
                    sse = M::madd(e, e, sse);
                    dout[k] = e * s.out.slope(o[k]);
                }
            }
            if t + 1 < n && t + 1 >= free {
                // This output was the next step's input: its error flows back through it too.
                for k in 0..n_out {
                    dout[k] = M::madd(ws.dz_in[k], s.out.slope(o[k]), dout[k]);
                }
            }
            copy_short::<4>(&mut ws.g, &dout[..n_out]);
            let dctx = &mut ws.dctx[..cp];
            let da = &mut ws.da[t * hp..(t + 1) * hp];
            let h = &ws.h[t * hp..(t + 1) * hp];
            let registers = !s.rnnpb && in_registers(HP) && cp == HP;
            if registers {
                let from: &[f64; HP] = dctx[..HP].try_into().expect("HP lanes");
                let mut a = gemv_fixed::<M, HP>(*from, dout, v);
                s.hidden.scale_by_slope_and_sum(&mut a, h, sum_da);
                put(da, a);
            } else {
                if s.rnnpb {
                    for j in 0..n_c {
                        dout[n_out + j] = dctx[j] * s.hidden.slope(o[n_out + j]);
                    }
                    da.fill(0.0);
                } else {
                    da.copy_from_slice(&dctx[..hp]);
                }
                gemv_rows::<M>(da, dout, v, hp);
                s.hidden.scale_by_slope_and_sum(da, h, sum_da);
            }
            if t >= free {
                for (j, d) in ws.dz_in.iter_mut().enumerate() {
                    *d = dot::<M>(&self.wt[j * hp..(j + 1) * hp], da);
                }
                s.skip
                    .back(&ws.z[t * n_z..t * n_z + s.n_in], &ws.g, &mut ws.dz_in);
            }
            if t > 0 {
                if registers {
                    let c = gemv_fixed::<M, HP>([0.0; HP], &da[..n_h], wc);
                    put(dctx, c);
                } else {
                    gemv_stripes::<M>(dctx, None, &da[..n_h], wc, cp);
                }
            }
        }
        let wt_pb = &self.wt[n_z * hp..];
        for k in 0..s.n_pb {
            let d = dot::<M>(&wt_pb[k * hp..k * hp + n_h], &sum_da[..n_h]);
            du[k] = d * s.squash.slope(p[k]);
        }
        if let Some(grad) = grad {
            assert_eq!(grad.len(), s.n_params());
            // dW[:, input|context] = DAᵀ Z and dV = DOUTᵀ H over all steps.
            if in_registers(HP) {
                sum_outer::<M, HP>(n, &ws.da, &ws.z, n_z, |j, col| {
                    for (i, x) in col[..n_h].iter().enumerate() {
                        grad[i * n_zf + j] = *x;
                    }
                });
                let v_off = s.v_off();
                sum_outer::<M, HP>(n, &ws.h, &ws.dout, n_ot, |m, row| {
                    grad[v_off + m * n_h..v_off + (m + 1) * n_h].copy_from_slice(&row[..n_h]);
                });
            } else {
                gemm_tn(n_h, n_z, n, &ws.da, hp, &ws.z, n_z, &mut grad[..], n_zf);
                let dv = &mut grad[s.v_off()..];
                gemm_tn(n_ot, n_h, n, &ws.dout, n_ot, &ws.h, hp, dv, n_h);
            }
            for i in 0..n_h {
                for k in 0..s.n_pb {
                    grad[i * n_zf + n_z + k] = sum_da[i] * p[k];
                }
            }
            grad[s.bh_off()..s.v_off()].copy_from_slice(&sum_da[..n_h]);
            let b_o = &mut grad[s.bo_off()..];
            b_o.fill(0.0);
            for t in 0..n {
                axpy::<M>(b_o, 1.0, &ws.dout[t * n_ot..(t + 1) * n_ot]);
            }
        }
        sse
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn normal_impl<M: Arith, const HP: usize>(
        &self,
        ws: &mut Workspace,
        targets: &[f64],
        n: usize,
        skip: usize,
        p: &[f64],
        jtj: &mut [f64],
        jte: &mut [f64],
    ) -> f64 {
        let s = self.shape;
        let (n_in, n_h, n_c, n_z, n_ot, n_out, n_pb) =
            (s.n_in, s.n_h, s.n_c, s.n_z(), s.n_ot(), s.n_out, s.n_pb);
        assert!(
            n <= ws.cap
                && targets.len() >= n * n_out
                && jtj.len() == n_pb * n_pb
                && jte.len() == n_pb
                && ws.free >= n,
            "the PB Jacobian is of a teacher-forced pass"
        );
        let hp = if HP > 0 { HP } else { s.hp() };
        let cp = s.cp();
        debug_assert_eq!(hp, s.hp());
        let wt_c = &self.wt[n_in * hp..n_z * hp];
        let wt_pb = &self.wt[n_z * hp..];
        jtj.fill(0.0);
        jte.fill(0.0);
        ws.tan_ctx.fill(0.0);
        // ∂a/∂u_k from the PB input is the same at every step.
        for k in 0..n_pb {
            let sq = s.squash.slope(p[k]);
            let base = &mut ws.tan_base[k * hp..(k + 1) * hp];
            for (x, w) in base.iter_mut().zip(&wt_pb[k * hp..(k + 1) * hp]) {
                *x = sq * w;
            }
        }
        let mut sse = 0.0;
        for t in 0..n {
            let h = &ws.h[t * hp..(t + 1) * hp];
            let o = &ws.o[t * n_ot..(t + 1) * n_ot];
            self.output_slopes(&mut ws.slope_o, o);
            for k in 0..n_pb {
                let th = &mut ws.tan_h[k * hp..(k + 1) * hp];
                let base = &ws.tan_base[k * hp..(k + 1) * hp];
                let tc = &ws.tan_ctx[k * cp..k * cp + n_c];
                if t > 0 && in_registers(HP) {
                    let init: &[f64; HP] = base.try_into().expect("HP lanes");
                    let mut a = gemv_fixed::<M, HP>(*init, tc, wt_c);
                    s.hidden.scale_by_slope(&mut a, h);
                    put(th, a);
                } else {
                    if t > 0 {
                        gemv_stripes::<M>(th, Some(base), tc, wt_c, hp);
                    } else {
                        th.copy_from_slice(base);
                    }
                    s.hidden.scale_by_slope(th, h);
                }
                if t < skip && !s.rnnpb {
                    continue; // warm-up: no error to weigh, and the context is the hidden layer
                }
                let to = &mut ws.tan_o[k * n_ot..(k + 1) * n_ot];
                self.output_tangent::<M>(to, &th[..n_h], &ws.slope_o);
                if s.rnnpb {
                    ws.tan_ctx[k * cp..k * cp + n_c].copy_from_slice(&to[n_out..]);
                }
            }
            if !s.rnnpb {
                // The SRNPB context is the hidden layer: this step's tangents feed the next.
                std::mem::swap(&mut ws.tan_h, &mut ws.tan_ctx);
            }
            if t < skip {
                continue;
            }
            let tgt = &targets[t * n_out..(t + 1) * n_out];
            sse = normal_step::<M>(o, tgt, &ws.tan_o, n_ot, jtj, jte, sse);
        }
        sse
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // both passes' inputs and outputs
    fn forward_normal_impl<M: Arith, const HP: usize>(
        &self,
        ws: &mut Workspace,
        inputs: &[f64],
        keeps: Option<&[f64]>,
        c0: &[f64],
        p: &[f64],
        n: usize,
        skip: usize,
        targets: &[f64],
        jtj: &mut [f64],
        jte: &mut [f64],
    ) -> f64 {
        let s = self.shape;
        let (n_in, n_h, n_c, n_z) = (s.n_in, s.n_h, s.n_c, s.n_z());
        let (n_ot, n_out, n_pb) = (s.n_ot(), s.n_out, s.n_pb);
        assert!(
            in_registers(HP)
                && HP == s.hp()
                && !s.rnnpb
                && n_pb <= FUSED_PB
                && n <= ws.cap
                && inputs.len() >= n * n_in
                && targets.len() >= n * n_out
                && c0.len() == n_c
                && p.len() == n_pb
                && jtj.len() == n_pb * n_pb
                && jte.len() == n_pb,
            "forward_normal_equations: shapes"
        );
        self.effective_bias::<M>(&mut ws.b_eff, p, HP);
        let b_eff: [f64; HP] = ws.b_eff[..HP].try_into().expect("HP lanes");
        let wt_z = &self.wt[..n_z * HP];
        let (wt_in, wt_c) = wt_z.split_at(n_in * HP);
        let wt_pb = &self.wt[n_z * HP..];
        ws.free = n;
        // [∂a/∂u_k from the PB input, the same at every step] for each PB, zeros past n_pb.
        let mut base = [[0.0; HP]; FUSED_PB];
        for (k, b) in base.iter_mut().enumerate().take(n_pb) {
            let sq = s.squash.slope(p[k]);
            for (x, w) in b.iter_mut().zip(&wt_pb[k * HP..(k + 1) * HP]) {
                *x = sq * w;
            }
        }
        jtj.fill(0.0);
        jte.fill(0.0);
        let mut sse = 0.0;
        // The last step's hidden outputs and their tangents: what this step's products read.
        let mut prev = [[0.0; HP]; 1 + FUSED_PB];
        for t in 0..n {
            let z = &mut ws.z[t * n_z..(t + 1) * n_z];
            copy_short::<4>(z, &inputs[t * n_in..(t + 1) * n_in]);
            let mut acc = [[0.0; HP]; 1 + FUSED_PB];
            acc[1..].copy_from_slice(&base);
            if t == 0 {
                z[n_in..].copy_from_slice(c0);
                acc[0] = gemv_fixed::<M, HP>(b_eff, z, wt_z);
            } else {
                copy_short::<HP>(&mut z[n_in..], &prev[0][..n_h]);
                acc[0] = gemv_fixed::<M, HP>(b_eff, &z[..n_in], wt_in);
                let a = std::array::from_fn(|c| &prev[c][..n_c]);
                gemv_cols::<M, HP, { 1 + FUSED_PB }, 8>(&mut acc, a, wt_c);
            }
            let mut h = acc[0];
            s.hidden.apply::<M>(&mut h);
            put(&mut ws.h[t * HP..], h);
            let o = &mut ws.o[t * n_ot..(t + 1) * n_ot];
            let keep = keeps.map(|k| &k[t * n_out..(t + 1) * n_out]);
            self.output_step::<M>(o, &h[..n_h], &ws.z[t * n_z..t * n_z + n_in], keep);
            self.output_slopes(&mut ws.slope_o, o);
            for k in 0..n_pb {
                let th = &mut acc[1 + k];
                s.hidden.scale_by_slope(th, &h);
                if t < skip {
                    continue; // warm-up: no error to weigh
                }
                let to = &mut ws.tan_o[k * n_ot..(k + 1) * n_ot];
                self.output_tangent::<M>(to, &th[..n_h], &ws.slope_o);
            }
            prev = acc;
            prev[0] = h;
            if t >= skip {
                let tgt = &targets[t * n_out..(t + 1) * n_out];
                sse = normal_step::<M>(o, tgt, &ws.tan_o, n_ot, jtj, jte, sse);
            }
        }
        sse
    }
}

/// Most PB units [`Net::forward_normal_equations`] runs in one pass (the default and the
/// paper's 3; fewer fill the unused columns with zeros).
pub(crate) const FUSED_PB: usize = 3;

/// One step's share of JᵀJ and Jᵀe (and the squared error, added to `sse`, returned): `o` the
/// step's outputs, `tan_o` each PB's output tangents (n_ot apart).
#[inline(always)]
fn normal_step<M: Arith>(
    o: &[f64],
    tgt: &[f64],
    tan_o: &[f64],
    n_ot: usize,
    jtj: &mut [f64],
    jte: &mut [f64],
    mut sse: f64,
) -> f64 {
    let n_pb = jte.len();
    for (m, (o, y)) in o.iter().zip(tgt).enumerate() {
        let e = o - y;
        sse = M::madd(e, e, sse);
        for k in 0..n_pb {
            let jk = tan_o[k * n_ot + m];
            jte[k] = M::madd(jk, e, jte[k]);
            for l in 0..n_pb {
                jtj[k * n_pb + l] = M::madd(jk, tan_o[l * n_ot + m], jtj[k * n_pb + l]);
            }
        }
    }
    sse
}

/// Whether a hidden layer padded to `hp` lanes is kept in registers: through each step's
/// products ([`gemv_fixed`]) and while [`sum_outer`] sums its weight gradients. Wider ones (and
/// the widths not compiled as constants, 0) go to the slice kernels and the packed matrix product,
/// which pays for its packing there.
pub(crate) const fn in_registers(hp: usize) -> bool {
    hp > 0 && hp <= 32
}

/// For each column j of `s` (n rows of `ls` columns), Σ_t s[t, j] · r[t] where r[t] is
/// the t-th row of `r` (HP wide), handed to `store(j, sum)`. A few columns at a time, their sums
/// kept in registers across all the steps: at a few dozen hidden units the packed matrix product
/// spends more time packing than summing. As many columns as leave the sums, the row and the
/// broadcast weight in sixteen AVX2 registers (four at 8 lanes: spilled sums cost a store and a
/// reload per multiply-add). The steps are summed in order, so the bits are the same on every
/// vector unit and for any number of columns.
#[inline(always)]
fn sum_outer<M: Arith, const HP: usize>(
    n: usize,
    r: &[f64],
    s: &[f64],
    ls: usize,
    store: impl FnMut(usize, &[f64; HP]),
) {
    assert!(r.len() >= n * HP && s.len() >= n * ls);
    if HP <= 8 {
        sum_outer_by::<M, HP, 4>(n, r, s, ls, store)
    } else if HP <= 16 {
        sum_outer_by::<M, HP, 2>(n, r, s, ls, store)
    } else {
        sum_outer_by::<M, HP, 1>(n, r, s, ls, store)
    }
}

/// [`sum_outer`] JB columns at a time.
#[inline(always)]
fn sum_outer_by<M: Arith, const HP: usize, const JB: usize>(
    n: usize,
    r: &[f64],
    s: &[f64],
    ls: usize,
    mut store: impl FnMut(usize, &[f64; HP]),
) {
    let mut j = 0;
    while j + JB <= ls {
        for (jj, col) in sum_columns::<M, HP, JB>(n, r, s, ls, j).iter().enumerate() {
            store(j + jj, col);
        }
        j += JB;
    }
    for j in j..ls {
        store(j, &sum_columns::<M, HP, 1>(n, r, s, ls, j)[0]);
    }
}

/// [`sum_outer`] of the JB columns from `j`.
#[inline(always)]
fn sum_columns<M: Arith, const HP: usize, const JB: usize>(
    n: usize,
    r: &[f64],
    s: &[f64],
    ls: usize,
    j: usize,
) -> [[f64; HP]; JB] {
    let mut acc = [[0.0; HP]; JB];
    for (row, srow) in r[..n * HP].chunks_exact(HP).zip(s.chunks_exact(ls)) {
        let row: &[f64; HP] = row.try_into().expect("a row of HP lanes");
        let sv: &[f64; JB] = srow[j..j + JB].try_into().expect("JB columns");
        for (a, &x) in acc.iter_mut().zip(sv) {
            for l in 0..HP {
                a[l] = M::madd(x, row[l], a[l]);
            }
        }
    }
    acc
}

/// C (m × n, row stride ldc) = Aᵀ B where A is k × m (row stride lda) and B is k × n (row stride
/// ldb), all row-major; overwrites C.
#[allow(clippy::too_many_arguments)] // a BLAS-style signature reads best here
fn gemm_tn(
    m: usize,
    n: usize,
    k: usize,
    a: &[f64],
    lda: usize,
    b: &[f64],
    ldb: usize,
    c: &mut [f64],
    ldc: usize,
) {
    if m == 0 || n == 0 {
        return;
    }
    assert!(a.len() >= k.saturating_sub(1) * lda + m || k == 0);
    assert!(b.len() >= k.saturating_sub(1) * ldb + n || k == 0);
    assert!(c.len() >= (m - 1) * ldc + n && n <= ldc && m <= lda && n <= ldb);
    if k == 0 {
        for i in 0..m {
            c[i * ldc..i * ldc + n].fill(0.0);
        }
        return;
    }
    // SAFETY: the asserts above keep every index matrixmultiply touches inside the slices.
    unsafe {
        matrixmultiply::dgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            1,
            lda as isize,
            b.as_ptr(),
            ldb as isize,
            1,
            0.0,
            c.as_mut_ptr(),
            ldc as isize,
            1,
        );
    }
}

#[cfg(test)]
mod gradcheck;

#[cfg(test)]
mod tests {
    use super::*;

    /// Loss, PB gradient and weight gradient of a random sequence at one kernel level.
    fn run(net: &Net, level: Level, free: usize) -> (f64, Vec<f64>, Vec<f64>) {
        let mut net = net.clone();
        net.set_level(level);
        let s = net.shape;
        let n = 37;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut data = |k: usize| {
            (0..k)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect::<Vec<_>>()
        };
        let (inputs, targets, p, c0) = (
            data(n * s.n_in),
            data(n * s.n_out),
            data(s.n_pb),
            data(s.n_c),
        );
        let mut ws = Workspace::new(&s, n);
        net.forward_closed(&mut ws, &inputs, n, free, &p, &c0);
        let (mut du, mut grad) = (vec![0.0; s.n_pb], vec![0.0; s.n_params()]);
        let sse = net.backward(&mut ws, &targets, n, 3, &p, &mut du, Some(&mut grad));
        (sse, du, grad)
    }

    #[test]
    fn kernel_levels_agree_and_the_vector_units_give_the_same_bits() {
        for (hidden, free) in [(10, 37), (20, 30), (27, 37), (40, 20)] {
            let config = Config {
                hidden,
                ..Config::default()
            };
            let net = Net::init(Shape::new(&config, 2), 1.0, hidden as u64);
            let plain = run(&net, Level::Plain, free);
            let best = kernels::level();
            let fast = run(&net, best, free);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
            assert!(
                close(plain.0, fast.0),
                "{hidden}: {} vs {}",
                plain.0,
                fast.0
            );
            let pairs = plain
                .1
                .iter()
                .zip(&fast.1)
                .chain(plain.2.iter().zip(&fast.2));
            assert!(pairs.into_iter().all(|(a, b)| close(*a, *b)), "{hidden}");
            if best == Level::Avx512 {
                assert_eq!(run(&net, Level::Avx2, free), fast, "{hidden}");
            }
        }
    }
}
