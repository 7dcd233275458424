//! Many pieces at once: the SRNPB forward pass and BPTT (teacher forced or closed loop) of up
//! to [`LANES`] pieces, one piece per vector lane.
//!
//! At a few dozen hidden units one piece's step is a chain of short products that leaves most of
//! the vector unit idle (ten units fill ten of sixteen padded lanes). Under fixed weights the
//! pieces of an epoch are independent, so lane s carries piece s and every product becomes a
//! broadcast weight times a vector of pieces, with no padding and no horizontal sums. Each lane
//! does the operations of [`Net::forward_closed`] and [`Net::backward`] in their order, so each piece's
//! loss, PB gradient and weight gradient are the bits of the one-piece pass (the tests check).

use super::kernels::{self, Arith, Fused, Level, Plain, dot};
use super::{Net, Shape};

/// Most pieces per pass: one AVX-512 register of f64, two AVX2 ones. Passes of up to four pieces
/// run four lanes wide (one AVX2 register), so a group of four pieces does no idle work.
pub(crate) const LANES: usize = 8;

/// A piece for one lane, in network units.
pub(crate) struct Lane<'a> {
    /// Rows from the piece's first input on, at least `n + 1` (row t + 1 is step t's target).
    pub rows: &'a [f64],
    /// The skip path's keep(z) of each input row (at least n × n_out); empty without a path.
    pub keeps: &'a [f64],
    /// Steps.
    pub n: usize,
    /// Leading steps that only warm up the context.
    pub skip: usize,
    /// Steps from which each input is the previous output (closed loop); `n` or more: teacher
    /// forced throughout.
    pub free: usize,
    /// PB outputs.
    pub p: &'a [f64],
}

/// Whether pieces of this shape can run in lanes with the one-piece pass's bits: an SRNPB whose
/// hidden layer the one-piece pass keeps in registers (wider ones sum their weight gradients in
/// another order).
pub(crate) fn fits(s: &Shape) -> bool {
    !s.rnnpb && s.n_h > 0 && super::in_registers(s.hp())
}

/// Bytes of a [`LaneWorkspace`] for pieces of up to `cap` steps.
pub(crate) fn workspace_bytes(s: &Shape, cap: usize) -> usize {
    let per_step = s.n_z() + 4 * s.n_out + s.n_h;
    (cap + 1) * per_step * LANES * std::mem::size_of::<f64>()
}

/// Buffers for passes over pieces of up to `cap` steps, step-major with the lanes innermost
/// (room for [`LANES`] lanes; a narrower pass uses the front).
#[derive(Clone, Debug)]
pub(crate) struct LaneWorkspace {
    cap: usize,
    /// Step t's [input | context], (cap + 1) × n_z: row t + 1's context is step t's hidden
    /// layer, and its input the data's (teacher forced) or step t's output (closed loop).
    z: Vec<f64>,
    /// Output layer, cap × n_out.
    o: Vec<f64>,
    /// keep(z) of the skip path, cap × n_out.
    keep: Vec<f64>,
    /// Step t's target, cap × n_out (in closed loop, row t + 1's input is the output instead).
    tgt: Vec<f64>,
    /// ∂E/∂(this step's input) of a closed-loop step, n_in.
    dz_in: Vec<f64>,
    /// ∂E/∂(hidden pre-activation), cap × n_h.
    da: Vec<f64>,
    /// ∂E/∂out, cap × n_out.
    dout: Vec<f64>,
    bias: Vec<f64>,
    dctx: Vec<f64>,
    sum_da: Vec<f64>,
    /// One piece's b_h + W_pb p, hp wide.
    b_eff: Vec<f64>,
    /// A PB column of W and one lane's Σ δ, n_h each, for the PB gradient.
    col: Vec<f64>,
    sums: Vec<f64>,
    /// W's input columns, hp wide each (zero-padded, as the one-piece pass reads them).
    w_in: Vec<f64>,
    /// One lane's input, ∂E/∂out and ∂E/∂input, n_in each, for the skip path.
    one: [Vec<f64>; 3],
}

impl LaneWorkspace {
    pub fn new(s: &Shape, cap: usize) -> LaneWorkspace {
        let cap = cap.max(1);
        LaneWorkspace {
            cap,
            z: vec![0.0; (cap + 1) * s.n_z() * LANES],
            o: vec![0.0; cap * s.n_out * LANES],
            keep: vec![0.0; cap * s.n_out * LANES],
            da: vec![0.0; cap * s.n_h * LANES],
            dout: vec![0.0; cap * s.n_out * LANES],
            bias: vec![0.0; s.n_h * LANES],
            dctx: vec![0.0; s.n_c * LANES],
            sum_da: vec![0.0; s.n_h * LANES],
            b_eff: vec![0.0; s.hp()],
            col: vec![0.0; s.n_h],
            sums: vec![0.0; s.n_h],
            tgt: vec![0.0; cap * s.n_out * LANES],
            dz_in: vec![0.0; s.n_in * LANES],
            w_in: vec![0.0; s.n_in * s.hp()],
            one: std::array::from_fn(|_| vec![0.0; s.n_in]),
        }
    }
}

/// A [`LaneWorkspace`]'s buffers seen `L` lanes wide.
struct Views<'a, const L: usize> {
    z: &'a mut [[f64; L]],
    o: &'a mut [[f64; L]],
    keep: &'a mut [[f64; L]],
    tgt: &'a mut [[f64; L]],
    dz_in: &'a mut [[f64; L]],
    da: &'a mut [[f64; L]],
    dout: &'a mut [[f64; L]],
    bias: &'a mut [[f64; L]],
    dctx: &'a mut [[f64; L]],
    sum_da: &'a mut [[f64; L]],
    b_eff: &'a mut [f64],
    col: &'a mut [f64],
    sums: &'a mut [f64],
    w_in: &'a mut [f64],
    one: &'a mut [Vec<f64>; 3],
}

impl LaneWorkspace {
    /// The buffers `L` (at most [`LANES`]) lanes wide, over the same steps.
    fn views<const L: usize>(&mut self) -> Views<'_, L> {
        fn wide<const L: usize>(v: &mut [f64], rows: usize) -> &mut [[f64; L]] {
            &mut v.as_chunks_mut::<L>().0[..rows]
        }
        let rows = |v: &Vec<f64>| v.len() / LANES;
        let (z, o, da) = (rows(&self.z), rows(&self.o), rows(&self.da));
        let (h, c, d) = (rows(&self.bias), rows(&self.dctx), rows(&self.dz_in));
        Views {
            z: wide(&mut self.z, z),
            o: wide(&mut self.o, o),
            keep: wide(&mut self.keep, o),
            tgt: wide(&mut self.tgt, o),
            dz_in: wide(&mut self.dz_in, d),
            da: wide(&mut self.da, da),
            dout: wide(&mut self.dout, o),
            bias: wide(&mut self.bias, h),
            dctx: wide(&mut self.dctx, c),
            sum_da: wide(&mut self.sum_da, h),
            b_eff: &mut self.b_eff,
            col: &mut self.col,
            sums: &mut self.sums,
            w_in: &mut self.w_in,
            one: &mut self.one,
        }
    }
}

/// One pass's pieces and what it fills.
pub(crate) struct Pass<'a> {
    /// 1 to [`LANES`] teacher-forced pieces of at most the workspace's `cap` steps.
    pub lanes: &'a [Lane<'a>],
    /// Context every piece starts from.
    pub c0: &'a [f64],
    /// Piece s's sum of squared errors goes to `sse[s]`.
    pub sse: &'a mut [f64],
    /// Piece s's ∂E/∂u goes to `du[s * n_pb..]`.
    pub du: &'a mut [f64],
    /// Each piece's ∂E/∂params is added in turn.
    pub grad: &'a mut [f64],
}

/// Forward pass and BPTT of a [`Pass`]'s pieces, each piece's results the bits of the one-piece
/// pass.
pub(crate) fn backprop(net: &Net, ws: &mut LaneWorkspace, job: Pass) {
    let s = net.shape;
    let Pass { lanes, c0, .. } = job;
    assert!(fits(&s) && (1..=LANES).contains(&lanes.len()));
    let (count, n_pb) = (lanes.len(), s.n_pb);
    assert!(c0.len() == s.n_c && job.sse.len() >= count && job.du.len() >= count * n_pb);
    assert_eq!(job.grad.len(), s.n_params());
    for l in lanes {
        assert!(l.n <= ws.cap && l.rows.len() >= (l.n + 1) * s.n_in && l.p.len() == s.n_pb);
        // With a skip path every lane brings its keeps (the lanes never compute them).
        assert!(if s.skip.is_some() {
            l.keeps.len() >= l.n * s.n_out
        } else {
            l.keeps.is_empty()
        });
        assert!(l.free >= l.n || s.n_in == s.n_out);
    }
    match net.level() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the level was detected on this CPU; the closure is inlined by force so its
        // loops get the wrapper's target features (see network.rs's dispatch).
        Level::Avx512 => unsafe {
            kernels::on_avx512(
                #[inline(always)]
                || pass::<Fused>(net, ws, job),
            )
        },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Level::Avx2 => unsafe {
            kernels::on_avx2(
                #[inline(always)]
                || pass::<Fused>(net, ws, job),
            )
        },
        _ => pass::<Plain>(net, ws, job),
    }
}

/// One pass as wide as the pieces need: four lanes for up to four, else eight.
#[inline(always)]
fn pass<M: Arith>(net: &Net, ws: &mut LaneWorkspace, job: Pass) {
    if job.lanes.len() <= 4 {
        run::<M, 4, 8>(net, ws, job)
    } else {
        run::<M, 8, 4>(net, ws, job)
    }
}

/// Runs `$call` over `0..$n` in blocks of `W` = 8 (where `$wide` >= 8), 4, 2 and 1: the widest
/// blocks keep `$wide` independent sums in flight, and the narrow ones keep the rest of the row
/// from running one sum at a time.
macro_rules! blocks {
    ($n:expr, $wide:expr, |$j:ident, $w:ident| $call:expr) => {{
        let n = $n;
        let mut $j = 0;
        if $wide >= 8 {
            while $j + 8 <= n {
                const $w: usize = 8;
                $call;
                $j += $w;
            }
        }
        while $j + 4 <= n {
            const $w: usize = 4;
            $call;
            $j += $w;
        }
        if $j + 2 <= n {
            const $w: usize = 2;
            $call;
            $j += $w;
        }
        if $j < n {
            const $w: usize = 1;
            $call;
        }
    }};
}

mod sums;

use sums::{context_deltas, dot_lanes, hidden_units, lane_of, outer, set_lane};

/// Per-lane step counts, warm-ups and first closed-loop steps (at least 1, as the one-piece
/// pass has it): lanes past `lanes.len()` run no steps.
fn counts<const L: usize>(lanes: &[Lane]) -> [[usize; L]; 3] {
    let mut c = [[0; L]; 3];
    for (l, lane) in lanes.iter().enumerate() {
        (c[0][l], c[1][l], c[2][l]) = (lane.n, lane.skip, lane.free.max(1));
    }
    c
}

/// Lays the pieces out step-major: inputs and targets (zero past a piece's rows), keeps, the input
/// columns of W, biases.
#[inline(always)]
fn gather<M: Arith, const L: usize>(
    net: &Net,
    ws: &mut Views<L>,
    lanes: &[Lane],
    c0: &[f64],
    steps: usize,
) {
    let s = net.shape;
    let (n_in, n_z, n_out, hp) = (s.n_in, s.n_z(), s.n_out, s.hp());
    for t in 0..=steps {
        ws.z[t * n_z..t * n_z + n_in].fill([0.0; L]);
    }
    ws.keep[..steps * n_out].fill([0.0; L]);
    ws.tgt[..steps * n_out].fill([0.0; L]);
    for (l, lane) in lanes.iter().enumerate() {
        let targets = &lane.rows[n_in..(lane.n + 1) * n_in];
        for (tt, row) in ws
            .tgt
            .chunks_exact_mut(n_out)
            .zip(targets.chunks_exact(n_in))
        {
            for (tk, x) in tt.iter_mut().zip(row) {
                tk[l] = *x;
            }
        }
        let rows = lane.rows[..(lane.n + 1) * n_in].chunks_exact(n_in);
        for (zt, row) in ws.z.chunks_exact_mut(n_z).zip(rows) {
            for (zk, x) in zt.iter_mut().zip(row) {
                zk[l] = *x;
            }
        }
        let keeps = lane.keeps.get(..lane.n * n_out).unwrap_or(&[]);
        for (kt, k) in ws.keep.iter_mut().zip(keeps) {
            kt[l] = *k;
        }
    }
    for (j, c) in c0.iter().enumerate() {
        ws.z[n_in + j] = [*c; L];
    }
    let w = net.params();
    for (j, col) in ws.w_in.chunks_exact_mut(hp).enumerate() {
        for (i, x) in col[..s.n_h].iter_mut().enumerate() {
            *x = w[i * s.n_zf() + j];
        }
    }
    ws.bias.fill([0.0; L]);
    for (l, lane) in lanes.iter().enumerate() {
        net.effective_bias::<M>(ws.b_eff, lane.p, hp);
        for (b, x) in ws.bias.iter_mut().zip(ws.b_eff.iter()) {
            b[l] = *x;
        }
    }
}

/// One pass `L` lanes wide, with blocks of `Q` sums (`L` × `Q` = 32 lanes of accumulators: eight
/// AVX2 registers, four AVX-512 ones) in the products.
#[inline(always)]
fn run<M: Arith, const L: usize, const Q: usize>(net: &Net, ws: &mut LaneWorkspace, job: Pass) {
    let s = net.shape;
    let Pass {
        lanes,
        c0,
        sse,
        du,
        grad,
    } = job;
    let (n_in, n_h, n_c, n_z, n_out, n_zf, n_pb) =
        (s.n_in, s.n_h, s.n_c, s.n_z(), s.n_out, s.n_zf(), s.n_pb);
    let hp = s.hp();
    let params = net.params();
    let w = &params[..s.bh_off()];
    let v = &params[s.v_off()..s.bo_off()];
    let b_o = &params[s.bo_off()..];
    let [n, skip, free] = counts::<L>(lanes);
    let steps = lanes.iter().map(|l| l.n).max().unwrap_or(0);
    let ws = &mut ws.views::<L>();
    gather::<M, L>(net, ws, lanes, c0, steps);
    let has_keep = s.skip.is_some();
    let closed = |t: usize, l: usize| t >= free[l] && t < n[l];

    // Forward: h_t = f(b_eff + W [x_t | h_{t-1}]) into row t + 1's context, o_t = g(b_o + V h_t).
    for t in 0..steps {
        for l in (0..lanes.len()).filter(|&l| closed(t, l)) {
            // The previous output is this step's input, and the skip path keeps it.
            let [x, kept, _] = &mut *ws.one;
            lane_of(&ws.o[(t - 1) * n_out..t * n_out], l, x);
            set_lane(&mut ws.z[t * n_z..t * n_z + n_in], l, x);
            if has_keep {
                s.skip.keep(x, kept);
                set_lane(&mut ws.keep[t * n_out..(t + 1) * n_out], l, kept);
            }
        }
        let (zt, rest) = ws.z[t * n_z..].split_at_mut(n_z);
        let h = &mut rest[n_in..n_z];
        blocks!(n_h, Q, |i, W| hidden_units::<M, L, W>(
            &s, w, n_zf, ws.bias, zt, h, i
        ));
        let h = &*h;
        for k in 0..n_out {
            let o = dot_lanes::<M, L>(&v[k * n_h..(k + 1) * n_h], h).map(|x| x + b_o[k]);
            let mut o = s.out.eval_lanes::<M, L>(o);
            if has_keep {
                let keep = &ws.keep[t * n_out + k];
                o.iter_mut().zip(keep).for_each(|(x, kx)| *x += kx);
            }
            ws.o[t * n_out + k] = o;
        }
    }

    // BPTT, steps in reverse; lanes past their piece's end carry exact zeros.
    let mut sse_l = [0.0; L];
    ws.dctx.fill([0.0; L]);
    ws.sum_da.fill([0.0; L]);
    ws.dz_in.fill([0.0; L]);
    for t in (0..steps).rev() {
        // Selects, not branches, so the lanes stay in vector registers.
        let live: [bool; L] = std::array::from_fn(|l| t < n[l] && t >= skip[l]);
        for k in 0..n_out {
            let o = ws.o[t * n_out + k];
            let tgt = ws.tgt[t * n_out + k];
            let e: [f64; L] = std::array::from_fn(|l| if live[l] { o[l] - tgt[l] } else { 0.0 });
            let slope = s.out.slope_lanes(o);
            for l in 0..L {
                sse_l[l] = M::madd(e[l], e[l], sse_l[l]);
            }
            let mut d: [f64; L] =
                std::array::from_fn(|l| if live[l] { e[l] * slope[l] } else { 0.0 });
            if t + 1 < steps {
                // Outputs fed back as the next step's input pass that step's error back too.
                let dz = ws.dz_in[k];
                for l in 0..L {
                    let back = M::madd(dz[l], slope[l], d[l]);
                    d[l] = if closed(t + 1, l) { back } else { d[l] };
                }
            }
            ws.dout[t * n_out + k] = d;
        }
        let dout = &ws.dout[t * n_out..(t + 1) * n_out];
        let h = &ws.z[(t + 1) * n_z + n_in..(t + 2) * n_z];
        for i in 0..n_h {
            let mut a = ws.dctx[i];
            for (k, dk) in dout.iter().enumerate() {
                let vk = v[k * n_h + i];
                for l in 0..L {
                    a[l] = M::madd(dk[l], vk, a[l]);
                }
            }
            let (sd, slope) = (&mut ws.sum_da[i], s.hidden.slope_lanes(h[i]));
            for l in 0..L {
                a[l] *= slope[l];
                sd[l] += a[l];
            }
            ws.da[t * n_h + i] = a;
        }
        if (0..lanes.len()).any(|l| closed(t, l)) {
            let da = &ws.da[t * n_h..(t + 1) * n_h];
            for (j, col) in ws.w_in.chunks_exact(hp).enumerate() {
                // Over hp weights (the padding adds nothing): the one-piece `dot`'s sums.
                let d = dot_lanes::<M, L>(col, da);
                for l in (0..lanes.len()).filter(|&l| closed(t, l)) {
                    ws.dz_in[j][l] = d[l];
                }
            }
            if has_keep {
                for l in (0..lanes.len()).filter(|&l| closed(t, l)) {
                    let [x, g, dz] = &mut *ws.one;
                    lane_of(&ws.z[t * n_z..t * n_z + n_in], l, x);
                    lane_of(&ws.dout[t * n_out..(t + 1) * n_out], l, g);
                    lane_of(ws.dz_in, l, dz);
                    s.skip.back(x, g, dz);
                    set_lane(ws.dz_in, l, dz);
                }
            }
        }
        if t > 0 {
            let da = &ws.da[t * n_h..(t + 1) * n_h];
            let dctx = &mut *ws.dctx;
            blocks!(n_c, Q, |j, W| context_deltas::<M, L, W>(
                w,
                n_zf,
                n_in + j,
                da,
                &mut dctx[j..j + W]
            ));
        }
    }

    // Each piece's loss and PB gradient, as `Net::backward` ends.
    for (l, lane) in lanes.iter().enumerate() {
        sse[l] = sse_l[l];
        for (x, sd) in ws.sums.iter_mut().zip(ws.sum_da.iter()) {
            *x = sd[l];
        }
        for k in 0..n_pb {
            for (c, i) in ws.col.iter_mut().zip(0..n_h) {
                *c = w[i * n_zf + n_z + k];
            }
            du[l * n_pb + k] = dot::<M>(ws.col, ws.sums) * s.squash.slope(lane.p[k]);
        }
    }

    // Weight gradients summed over the steps in order, each piece's added to `grad` in turn.
    let m = lanes.len();
    let add = |g: &mut f64, x: &[f64; L]| {
        for xl in &x[..m] {
            *g += xl;
        }
    };
    outer::<M, L, Q>(steps, ws.da, n_h, 0, n_h, ws.z, n_z, 0, n_z, |i, j, x| {
        add(&mut grad[i * n_zf + j], x)
    });
    let v_off = s.v_off();
    outer::<M, L, Q>(
        steps,
        ws.dout,
        n_out,
        0,
        n_out,
        &ws.z[n_z..],
        n_z,
        n_in,
        n_h,
        |k, i, x| add(&mut grad[v_off + k * n_h + i], x),
    );
    for i in 0..n_h {
        let sd = &ws.sum_da[i];
        for k in 0..n_pb {
            let x: [f64; L] =
                std::array::from_fn(|l| sd[l] * lanes.get(l).map_or(0.0, |ln| ln.p[k]));
            add(&mut grad[i * n_zf + n_z + k], &x);
        }
        add(&mut grad[s.bh_off() + i], sd);
    }
    for k in 0..n_out {
        let mut b = [0.0; L];
        for t in 0..steps {
            let d = &ws.dout[t * n_out + k];
            for l in 0..L {
                b[l] = M::madd(1.0, d[l], b[l]);
            }
        }
        add(&mut grad[s.bo_off() + k], &b);
    }
}

#[cfg(test)]
mod tests;
