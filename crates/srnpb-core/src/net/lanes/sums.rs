//! The lane-wise sums of the passes, each in the one-piece pass's order.

use super::super::Shape;
use super::super::kernels::Arith;

/// Lane `l` of `src` into `dst`.
pub(super) fn lane_of<const L: usize>(src: &[[f64; L]], l: usize, dst: &mut [f64]) {
    dst.iter_mut().zip(src).for_each(|(d, s)| *d = s[l]);
}

/// `src` into lane `l` of `dst`.
pub(super) fn set_lane<const L: usize>(dst: &mut [[f64; L]], l: usize, src: &[f64]) {
    dst.iter_mut().zip(src).for_each(|(d, s)| d[l] = *s);
}

/// Hidden units i..i + Q of one step: f(b_eff + Σ_j z_j w_ij), the sum in the one-piece order.
#[inline(always)]
pub(super) fn hidden_units<M: Arith, const L: usize, const Q: usize>(
    s: &Shape,
    w: &[f64],
    n_zf: usize,
    bias: &[[f64; L]],
    z: &[[f64; L]],
    h: &mut [[f64; L]],
    i: usize,
) {
    let mut acc: [[f64; L]; Q] = std::array::from_fn(|q| bias[i + q]);
    for (j, zj) in z.iter().enumerate() {
        for (q, a) in acc.iter_mut().enumerate() {
            let wij = w[(i + q) * n_zf + j];
            for l in 0..L {
                a[l] = M::madd(zj[l], wij, a[l]);
            }
        }
    }
    for (q, a) in acc.into_iter().enumerate() {
        h[i + q] = s.hidden.eval_lanes::<M, L>(a);
    }
}

/// Context deltas j..j + Q (weight columns `col`..) of one step: Σ_i δ_i w_ij in the one-piece
/// order, Q columns at a time so the sums' chains overlap.
#[inline(always)]
pub(super) fn context_deltas<M: Arith, const L: usize, const Q: usize>(
    w: &[f64],
    n_zf: usize,
    col: usize,
    da: &[[f64; L]],
    dctx: &mut [[f64; L]],
) {
    let mut acc = [[0.0; L]; Q];
    for (i, di) in da.iter().enumerate() {
        let wi: &[f64; Q] = w[i * n_zf + col..i * n_zf + col + Q]
            .try_into()
            .expect("Q weights");
        for (a, wij) in acc.iter_mut().zip(wi) {
            for l in 0..L {
                a[l] = M::madd(di[l], *wij, a[l]);
            }
        }
    }
    dctx.copy_from_slice(&acc);
}

/// [`crate::net::kernels::dot`] of a weight row with a vector of lanes, lane by lane: the same
/// partial sums and the same final tree. A row longer than `x` (zero-padded to whole blocks)
/// gives the sums of `dot` over the padded length, whose zero products change nothing.
#[inline(always)]
pub(super) fn dot_lanes<M: Arith, const L: usize>(w: &[f64], x: &[[f64; L]]) -> [f64; L] {
    let blocks = w.len() / 8 * 8;
    let mut acc = [[0.0; L]; 8];
    for (i, (wi, xi)) in w[..blocks].iter().zip(x).enumerate() {
        let a = &mut acc[i % 8];
        for l in 0..L {
            a[l] = M::madd(*wi, xi[l], a[l]);
        }
    }
    let mut tail = [0.0; L];
    for (wi, xi) in w[blocks..].iter().zip(x.get(blocks..).unwrap_or(&[])) {
        for l in 0..L {
            tail[l] = M::madd(*wi, xi[l], tail[l]);
        }
    }
    std::array::from_fn(|l| {
        let a = |k: usize| acc[k][l];
        ((a(0) + a(4)) + (a(1) + a(5))) + ((a(2) + a(6)) + (a(3) + a(7))) + tail[l]
    })
}

/// For rows i of `x` (columns x0.. of its ls_x-wide steps) and j of `y` (y0.., ls_y wide),
/// Σ_t y[t][j] · x[t][i] over `steps` steps in order, handed to `store(i, j, sum)`; J sums at a
/// time stay in registers across the steps.
#[allow(clippy::too_many_arguments)] // two strided operands and their extents
#[inline(always)]
pub(super) fn outer<M: Arith, const L: usize, const J: usize>(
    steps: usize,
    x: &[[f64; L]],
    ls_x: usize,
    x0: usize,
    nx: usize,
    y: &[[f64; L]],
    ls_y: usize,
    y0: usize,
    ny: usize,
    mut store: impl FnMut(usize, usize, &[f64; L]),
) {
    for i in 0..nx {
        blocks!(ny, J, |j, W| {
            let acc = outer_row::<M, L, W>(steps, x, ls_x, x0 + i, y, ls_y, y0 + j);
            for (b, sum) in acc.iter().enumerate() {
                store(i, j + b, sum);
            }
        });
    }
}

/// The J sums of [`outer`] of row i from column j.
#[inline(always)]
pub(super) fn outer_row<M: Arith, const L: usize, const J: usize>(
    steps: usize,
    x: &[[f64; L]],
    ls_x: usize,
    i: usize,
    y: &[[f64; L]],
    ls_y: usize,
    j: usize,
) -> [[f64; L]; J] {
    let mut acc = [[0.0; L]; J];
    let rows = x.chunks_exact(ls_x).zip(y.chunks_exact(ls_y));
    for (xt, yt) in rows.take(steps) {
        let xi = xt[i];
        let ys: &[[f64; L]; J] = yt[j..j + J].try_into().expect("J columns");
        for (b, yb) in acc.iter_mut().zip(ys) {
            for l in 0..L {
                b[l] = M::madd(yb[l], xi[l], b[l]);
            }
        }
    }
    acc
}
