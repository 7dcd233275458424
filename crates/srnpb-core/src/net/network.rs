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
use super::shape::{Shape, Skip};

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
}

/// Most PB units [`Net::forward_normal_equations`] runs in one pass (the default and the
/// paper's 3; fewer fill the unused columns with zeros).
pub(crate) const FUSED_PB: usize = 3;

/// Whether a hidden layer padded to `hp` lanes is kept in registers: through each step's
/// products ([`gemv_fixed`]) and while [`sum_outer`] sums its weight gradients. Wider ones (and
/// the widths not compiled as constants, 0) go to the slice kernels and the packed matrix product,
/// which pays for its packing there.
pub(crate) const fn in_registers(hp: usize) -> bool {
    hp > 0 && hp <= 32
}

mod backward;

#[cfg(test)]
mod gradcheck;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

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
