//! Vector kernels and activations written so LLVM vectorises them, in two flavours: plain
//! multiply-add and fused (FMA), chosen once at run time.
//!
//! Loops are in a fixed order, so results are bit-identical from run to run on one machine.

use crate::config::Activation;

/// Multiply-add flavour; monomorphised so the choice costs nothing in the loops.
pub(crate) trait Arith: Copy + Send + Sync + 'static {
    /// a * b + c.
    fn madd(a: f64, b: f64, c: f64) -> f64;
}

/// a * b + c with two roundings (any x86-64).
#[derive(Clone, Copy)]
pub(crate) struct Plain;
impl Arith for Plain {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// a * b + c with one rounding; only used where the CPU has FMA.
#[derive(Clone, Copy)]
pub(crate) struct Fused;
impl Arith for Fused {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// Widest vector unit the kernels may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Level {
    /// Any x86-64 (SSE2) or another architecture: plain multiply-add.
    Plain,
    /// AVX2 and FMA.
    Avx2,
    /// AVX-512 (F and VL) besides AVX2 and FMA.
    Avx512,
}

/// The widest level this CPU runs (checked once, cached by std).
pub(crate) fn level() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        if has!("avx2") && has!("fma") {
            if has!("avx512f") && has!("avx512vl") {
                return Level::Avx512;
            }
            return Level::Avx2;
        }
    }
    Level::Plain
}

/// Runs `f` compiled for AVX2+FMA (it is inlined into this function's target features).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn on_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// Runs `f` compiled for AVX-512 (it is inlined into this function's target features).
///
/// # Safety
/// The CPU must have AVX-512 F and VL, AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
pub(crate) unsafe fn on_avx512<R>(f: impl FnOnce() -> R) -> R {
    f()
}

// Loops below walk fixed blocks of eight lanes (one AVX-512 register, two AVX2 ones) and then the
// rest: hidden-unit vectors are padded to whole blocks, so the rest is empty there, and a plain
// loop would be vectorised with a longer stride that ten- or twenty-wide rows never reach.

/// Lanes per block.
const B: usize = 8;

/// A block of lanes by value: loading every operand before storing tells LLVM the output does
/// not alias the inputs, which it cannot see once the kernels are inlined, and which it needs to
/// use vector registers.
#[inline(always)]
fn blk(x: &[f64]) -> [f64; B] {
    x.try_into().expect("a block of B lanes")
}

/// y += a * x.
#[inline(always)]
pub(crate) fn axpy<M: Arith>(y: &mut [f64], a: f64, x: &[f64]) {
    let n = y.len().min(x.len());
    let (y, x) = (&mut y[..n], &x[..n]);
    let mut yc = y.chunks_exact_mut(B);
    let mut xc = x.chunks_exact(B);
    for (yy, xx) in (&mut yc).zip(&mut xc) {
        let (yv, xv) = (blk(yy), blk(xx));
        yy.copy_from_slice(&std::array::from_fn::<f64, B, _>(|l| {
            M::madd(a, xv[l], yv[l])
        }));
    }
    for (yi, xi) in yc.into_remainder().iter_mut().zip(xc.remainder()) {
        *yi = M::madd(a, *xi, *yi);
    }
}

/// v[i] = f(v[i]) in blocks of lanes.
#[inline(always)]
fn map_blocks(v: &mut [f64], f: impl Fn(f64) -> f64) {
    let mut c = v.chunks_exact_mut(B);
    for b in &mut c {
        // By value, lane by lane: LLVM then keeps the whole block in one vector register
        // (over the slice it split the block into pairs of lanes).
        let x = blk(b);
        b.copy_from_slice(&std::array::from_fn::<f64, B, _>(|l| f(x[l])));
    }
    for x in c.into_remainder() {
        *x = f(*x);
    }
}

/// d[i] *= f(y[i]) in blocks of lanes.
#[inline(always)]
fn scale_blocks(d: &mut [f64], y: &[f64], f: impl Fn(f64) -> f64) {
    let n = d.len().min(y.len());
    let (d, y) = (&mut d[..n], &y[..n]);
    let mut dc = d.chunks_exact_mut(B);
    let mut yc = y.chunks_exact(B);
    for (dd, yy) in (&mut dc).zip(&mut yc) {
        let (dv, yv) = (blk(dd), blk(yy));
        dd.copy_from_slice(&std::array::from_fn::<f64, B, _>(|l| dv[l] * f(yv[l])));
    }
    for (di, yi) in dc.into_remainder().iter_mut().zip(yc.remainder()) {
        *di *= f(*yi);
    }
}

/// y += Σ_j a[j] * x_j over the rows of `rows` (`cols` values each), four rows per pass so `y`
/// is loaded and stored a quarter as often.
#[inline(always)]
pub(crate) fn gemv_rows<M: Arith>(y: &mut [f64], a: &[f64], rows: &[f64], cols: usize) {
    let n = y.len();
    debug_assert!(cols >= n && (a.is_empty() || rows.len() >= (a.len() - 1) * cols + n));
    let mut j = 0;
    while j + 4 <= a.len() {
        let (a0, a1, a2, a3) = (a[j], a[j + 1], a[j + 2], a[j + 3]);
        let r0 = &rows[j * cols..j * cols + n];
        let r1 = &rows[(j + 1) * cols..(j + 1) * cols + n];
        let r2 = &rows[(j + 2) * cols..(j + 2) * cols + n];
        let r3 = &rows[(j + 3) * cols..(j + 3) * cols + n];
        rows4::<M>(y, [a0, a1, a2, a3], [r0, r1, r2, r3]);
        j += 4;
    }
    while j < a.len() {
        axpy::<M>(y, a[j], &rows[j * cols..j * cols + n]);
        j += 1;
    }
}

/// y[i] += Σ_k a[k] r[k][i] over four rows, in blocks of lanes.
#[inline(always)]
fn rows4<M: Arith>(y: &mut [f64], a: [f64; 4], r: [&[f64]; 4]) {
    let n = y.len();
    let [r0, r1, r2, r3] = r.map(|r| &r[..n]);
    let blocks = n / B * B;
    let rows = r0
        .chunks_exact(B)
        .zip(r1.chunks_exact(B))
        .zip(r2.chunks_exact(B))
        .zip(r3.chunks_exact(B));
    for (yb, (((b0, b1), b2), b3)) in y[..blocks].chunks_exact_mut(B).zip(rows) {
        let (s0, b0, b1, b2, b3) = (blk(yb), blk(b0), blk(b1), blk(b2), blk(b3));
        yb.copy_from_slice(&std::array::from_fn::<f64, B, _>(|l| {
            let s = M::madd(a[0], b0[l], s0[l]);
            let s = M::madd(a[1], b1[l], s);
            let s = M::madd(a[2], b2[l], s);
            M::madd(a[3], b3[l], s)
        }));
    }
    for i in blocks..n {
        let s = M::madd(a[0], r0[i], y[i]);
        let s = M::madd(a[1], r1[i], s);
        let s = M::madd(a[2], r2[i], s);
        y[i] = M::madd(a[3], r3[i], s);
    }
}

/// Lanes of y that [`gemv_stripes`] keeps in registers over all the rows.
const STRIPE: usize = 32;

/// y = init + Σ_j a[j] · rows[j] (init zero if `None`; rows `cols` apart), a wide layer's
/// recurrent product. Up to two stripes of `STRIPE` lanes, each stripe's sums stay in registers
/// over all the rows, so y is never stored and reloaded. Wider layers go four rows at a time
/// ([`gemv_rows`]): their rows come from beyond L1, and a stripe's walk down the columns is slower
/// than reading row after row (crates/srnpb-core/README.md, "Copies, spills and stripes").
/// Every lane sums its rows in order either way: the same bits.
#[inline(always)]
pub(crate) fn gemv_stripes<M: Arith>(
    y: &mut [f64],
    init: Option<&[f64]>,
    a: &[f64],
    rows: &[f64],
    cols: usize,
) {
    let n = y.len();
    assert!(
        init.is_none_or(|x| x.len() >= n)
            && (a.is_empty() || (cols >= n && rows.len() >= (a.len() - 1) * cols + n)),
        "gemv_stripes: shapes"
    );
    if n > 2 * STRIPE {
        match init {
            Some(x) => y.copy_from_slice(&x[..n]),
            None => y.fill(0.0),
        }
        gemv_rows::<M>(y, a, rows, cols);
        return;
    }
    // No closures here: left out of line, their multiply-adds would lose the caller's vector
    // target features (and become calls).
    let full = n / STRIPE;
    let blocks = full * STRIPE + (n - full * STRIPE) / B * B;
    for off in (0..full * STRIPE).step_by(STRIPE) {
        stripe::<M, STRIPE>(y, init, a, rows, cols, off);
    }
    for off in (full * STRIPE..blocks).step_by(B) {
        stripe::<M, B>(y, init, a, rows, cols, off);
    }
    for off in blocks..n {
        stripe::<M, 1>(y, init, a, rows, cols, off);
    }
}

/// The `S` lanes of [`gemv_stripes`] from `off`.
#[inline(always)]
fn stripe<M: Arith, const S: usize>(
    y: &mut [f64],
    init: Option<&[f64]>,
    a: &[f64],
    rows: &[f64],
    cols: usize,
    off: usize,
) {
    let mut acc: [f64; S] = match init {
        Some(x) => x[off..off + S].try_into().expect("S lanes"),
        None => [0.0; S],
    };
    for (j, &aj) in a.iter().enumerate() {
        let r: &[f64; S] = rows[j * cols + off..j * cols + off + S]
            .try_into()
            .expect("S lanes");
        for l in 0..S {
            acc[l] = M::madd(aj, r[l], acc[l]);
        }
    }
    y[off..off + S].copy_from_slice(&acc);
}

/// init + Σ_j a[j] · rows[j] for consecutive rows of `HP` lanes: the same sums in the same order
/// as [`gemv_stripes`], all `HP` of them kept in registers (the
/// recurrent steps are a chain of these, so every store and reload is on it).
#[inline(always)]
pub(crate) fn gemv_fixed<M: Arith, const HP: usize>(
    init: [f64; HP],
    a: &[f64],
    rows: &[f64],
) -> [f64; HP] {
    assert!(
        rows.len() >= a.len() * HP,
        "gemv_fixed: fewer rows than weights"
    );
    let mut acc = init;
    for (&aj, r) in a.iter().zip(rows.chunks_exact(HP)) {
        let r: &[f64; HP] = r.try_into().expect("a row of HP lanes");
        for l in 0..HP {
            acc[l] = M::madd(aj, r[l], acc[l]);
        }
    }
    acc
}

/// acc[c] += Σ_j a[c][j] · rows[j] for `C` vectors at once over consecutive rows of `HP` lanes:
/// for each vector the same sums in the same order as [`gemv_fixed`]. The vectors share each
/// row's loads and their chains of multiply-adds overlap, which one product at a time cannot (a
/// short chain is bound by the multiply-add's latency, not by its throughput).
#[inline(always)]
pub(crate) fn gemv_cols<M: Arith, const HP: usize, const C: usize, const S: usize>(
    acc: &mut [[f64; HP]; C],
    a: [&[f64]; C],
    rows: &[f64],
) {
    let n = a[0].len();
    assert!(
        HP.is_multiple_of(S) && a.iter().all(|x| x.len() == n) && rows.len() >= n * HP,
        "gemv_cols: ragged vectors or fewer rows than weights"
    );
    // Stripes of S lanes, so the C · S sums stay in registers beside the row.
    for s0 in (0..HP).step_by(S) {
        let mut st = [[0.0; S]; C];
        for c in 0..C {
            st[c].copy_from_slice(&acc[c][s0..s0 + S]);
        }
        for (j, r) in rows.chunks_exact(HP).take(n).enumerate() {
            let r: &[f64; S] = r[s0..s0 + S].try_into().expect("a stripe of S lanes");
            for c in 0..C {
                let aj = a[c][j];
                for l in 0..S {
                    st[c][l] = M::madd(aj, r[l], st[c][l]);
                }
            }
        }
        for c in 0..C {
            acc[c][s0..s0 + S].copy_from_slice(&st[c]);
        }
    }
}

/// dst[..HP] = v: a copy of known length, moved in registers (a slice copy calls memcpy, whose
/// call and stores sit on every step's chain).
#[inline(always)]
pub(crate) fn put<const HP: usize>(dst: &mut [f64], v: [f64; HP]) {
    let d: &mut [f64; HP] = (&mut dst[..HP]).try_into().expect("HP lanes");
    *d = v;
}

/// dst[..src.len()] = src for a short src (at most N values; longer ones are copied as usual):
/// N guarded moves, which LLVM neither turns into a memcpy call nor leaves out of line.
#[inline(always)]
pub(crate) fn copy_short<const N: usize>(dst: &mut [f64], src: &[f64]) {
    let n = src.len();
    let dst = &mut dst[..n];
    if n > N {
        dst.copy_from_slice(src);
        return;
    }
    for i in 0..N {
        if i < n {
            dst[i] = src[i];
        }
    }
}

/// Σ a[i] b[i] with eight independent partial sums (a fixed order, so deterministic).
#[inline(always)]
pub(crate) fn dot<M: Arith>(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 8];
    let mut ca = a.chunks_exact(8);
    let mut cb = b.chunks_exact(8);
    for (xa, xb) in (&mut ca).zip(&mut cb) {
        let (xa, xb) = (blk(xa), blk(xb));
        acc = std::array::from_fn(|k| M::madd(xa[k], xb[k], acc[k]));
    }
    let mut tail = 0.0;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        tail = M::madd(*x, *y, tail);
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

const LOG2E: f64 = std::f64::consts::LOG2_E;
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// 1.5 * 2^52: adding it rounds to an integer and leaves that integer in the low mantissa bits.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// e^x to about 1 ulp, branch-free so loops over it vectorise; NaN stays NaN.
#[inline(always)]
pub(crate) fn exp<M: Arith>(x: f64) -> f64 {
    // Keeps 2^n a normal number; clamp lets NaN through.
    let x = x.clamp(-708.0, 708.0);
    let t = M::madd(x, LOG2E, ROUND);
    let n = t - ROUND;
    let r = M::madd(-n, LN2_HI, x);
    let r = M::madd(-n, LN2_LO, r);
    // Taylor series to r^13: |r| <= ln2/2 makes the remainder < 1e-17.
    let mut p = 1.0 / 6_227_020_800.0;
    p = M::madd(p, r, 1.0 / 479_001_600.0);
    p = M::madd(p, r, 1.0 / 39_916_800.0);
    p = M::madd(p, r, 1.0 / 3_628_800.0);
    p = M::madd(p, r, 1.0 / 362_880.0);
    p = M::madd(p, r, 1.0 / 40_320.0);
    p = M::madd(p, r, 1.0 / 5_040.0);
    p = M::madd(p, r, 1.0 / 720.0);
    p = M::madd(p, r, 1.0 / 120.0);
    p = M::madd(p, r, 1.0 / 24.0);
    p = M::madd(p, r, 1.0 / 6.0);
    p = M::madd(p, r, 0.5);
    p = M::madd(p, r, 1.0);
    p = M::madd(p, r, 1.0);
    let scale = f64::from_bits(t.to_bits().wrapping_shl(52).wrapping_add(1023u64 << 52));
    p * scale
}

/// tanh x from [`exp`]; exact enough that 1 - tanh² is its derivative to ~1e-16.
#[inline(always)]
pub(crate) fn tanh<M: Arith>(x: f64) -> f64 {
    let e = exp::<M>(-2.0 * x.abs());
    ((1.0 - e) / (1.0 + e)).copysign(x)
}

/// 1 / (1 + e^-x) from [`exp`].
#[inline(always)]
pub(crate) fn logistic<M: Arith>(x: f64) -> f64 {
    1.0 / (1.0 + exp::<M>(-x))
}

impl Activation {
    /// f(x) in place over a slice.
    #[inline(always)]
    pub(crate) fn apply<M: Arith>(self, v: &mut [f64]) {
        match self {
            Activation::Logistic => map_blocks(v, logistic::<M>),
            Activation::Tanh => map_blocks(v, tanh::<M>),
            Activation::Linear => {}
        }
    }

    /// f(x) lane by lane over a block held by value, so the whole block stays in vector registers.
    #[inline(always)]
    pub(crate) fn eval_lanes<M: Arith, const L: usize>(self, x: [f64; L]) -> [f64; L] {
        // A loop, not map or from_fn: those were left out of line in wide callers, and out of
        // line the exp's multiply-adds lost the caller's target features (software fma calls).
        let mut y = x;
        match self {
            Activation::Logistic => y.iter_mut().for_each(|v| *v = logistic::<M>(*v)),
            Activation::Tanh => y.iter_mut().for_each(|v| *v = tanh::<M>(*v)),
            Activation::Linear => {}
        }
        y
    }

    /// f(x) of one value.
    #[inline(always)]
    pub(crate) fn eval<M: Arith>(self, x: f64) -> f64 {
        match self {
            Activation::Logistic => logistic::<M>(x),
            Activation::Tanh => tanh::<M>(x),
            Activation::Linear => x,
        }
    }

    /// f'(x) written in terms of the output y = f(x).
    #[inline(always)]
    pub(crate) fn slope(self, y: f64) -> f64 {
        match self {
            Activation::Logistic => y * (1.0 - y),
            Activation::Tanh => 1.0 - y * y,
            Activation::Linear => 1.0,
        }
    }

    /// f'(x) lane by lane from the outputs y, a block held by value (see [`Self::eval_lanes`]).
    #[inline(always)]
    pub(crate) fn slope_lanes<const L: usize>(self, y: [f64; L]) -> [f64; L] {
        std::array::from_fn(|l| self.slope(y[l]))
    }

    /// v[i] *= f'(x_i) given outputs y.
    #[inline(always)]
    pub(crate) fn scale_by_slope(self, v: &mut [f64], y: &[f64]) {
        match self {
            Activation::Logistic => scale_blocks(v, y, |y| y * (1.0 - y)),
            Activation::Tanh => scale_blocks(v, y, |y| 1.0 - y * y),
            Activation::Linear => {}
        }
    }

    /// d[i] *= f'(x_i) given outputs y, and acc += d.
    #[inline(always)]
    pub(crate) fn scale_by_slope_and_sum(self, d: &mut [f64], y: &[f64], acc: &mut [f64]) {
        let n = d.len().min(y.len()).min(acc.len());
        let (d, y, acc) = (&mut d[..n], &y[..n], &mut acc[..n]);
        let step = |d: &mut f64, y: f64, a: &mut f64| {
            *d *= self.slope(y);
            *a += *d;
        };
        let blocks = n / B * B;
        for ((dd, yy), aa) in d[..blocks]
            .chunks_exact_mut(B)
            .zip(y[..blocks].chunks_exact(B))
            .zip(acc[..blocks].chunks_exact_mut(B))
        {
            let (mut dv, yv, mut av) = (blk(dd), blk(yy), blk(aa));
            for l in 0..B {
                step(&mut dv[l], yv[l], &mut av[l]);
            }
            dd.copy_from_slice(&dv);
            aa.copy_from_slice(&av);
        }
        for i in blocks..n {
            step(&mut d[i], y[i], &mut acc[i]);
        }
    }

    /// Output range (low, high) the data scaler maps training data into.
    pub(crate) fn target_range(self) -> (f64, f64) {
        match self {
            Activation::Logistic => (0.1, 0.9),
            Activation::Tanh => (-0.8, 0.8),
            Activation::Linear => (-1.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check<M: Arith>() {
        let mut worst = 0.0f64;
        for i in -4000..=4000 {
            let x = i as f64 * 0.01;
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            worst = worst.max(rel(exp::<M>(x), x.exp()));
            worst = worst.max((tanh::<M>(x) - x.tanh()).abs());
            worst = worst.max((logistic::<M>(x) - 1.0 / (1.0 + (-x).exp())).abs());
        }
        assert!(worst < 4e-16, "worst error {worst:e}");
        assert!(exp::<M>(f64::NAN).is_nan() && tanh::<M>(f64::NAN).is_nan());
        assert_eq!(tanh::<M>(1e4), 1.0);
        assert!(logistic::<M>(-1e4) < 1e-300);
        assert!(exp::<M>(-1e4) >= 0.0 && exp::<M>(1e4).is_finite());
    }

    #[test]
    fn activations_match_libm() {
        check::<Plain>();
        if level() != Level::Plain {
            check::<Fused>();
        }
    }

    #[test]
    fn dot_and_gemv() {
        let a: Vec<f64> = (0..19).map(|i| i as f64).collect();
        assert_eq!(
            dot::<Plain>(&a, &a),
            (0..19).map(|i| (i * i) as f64).sum::<f64>()
        );
        // 6 rows of 3 columns, use the first 2 columns of each row.
        let rows: Vec<f64> = (0..18).map(|i| i as f64).collect();
        let coef = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let mut y = [0.0; 2];
        gemv_rows::<Plain>(&mut y, &coef, &rows, 3);
        let expect0: f64 = (0..6).map(|j| coef[j] * (3 * j) as f64).sum();
        let expect1: f64 = (0..6).map(|j| coef[j] * (3 * j + 1) as f64).sum();
        assert_eq!(y, [expect0, expect1]);
    }

    #[test]
    fn stripes_sum_as_rows_do() {
        // Widths across stripes, blocks and single lanes, and the wide ones four rows at a time.
        for n in [3, 8, 19, 32, 40, 72, 264] {
            let (m, cols) = (n + 5, n + 2);
            let rows: Vec<f64> = (0..m * cols)
                .map(|i| ((i * 7919) % 1000) as f64 / 999.0 - 0.5)
                .collect();
            let a: Vec<f64> = (0..m).map(|j| (j as f64 * 0.37).sin()).collect();
            let init: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
            let mut expect = init.clone();
            gemv_rows::<Plain>(&mut expect, &a, &rows, cols);
            let mut zero = vec![0.0; n];
            gemv_rows::<Plain>(&mut zero, &a, &rows, cols);
            let mut y = vec![f64::NAN; n];
            gemv_stripes::<Plain>(&mut y, Some(&init), &a, &rows, cols);
            assert_eq!(y, expect, "n {n}");
            gemv_stripes::<Plain>(&mut y, None, &a, &rows, cols);
            assert_eq!(y, zero, "n {n}, from zero");
        }
    }
}
