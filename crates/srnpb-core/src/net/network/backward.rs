//! BPTT and the forward-mode PB Jacobian's normal equations, and the sums they are made of.

use super::*;

impl Net {
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn backward_impl<M: Arith, const HP: usize>(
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
    pub(super) fn normal_impl<M: Arith, const HP: usize>(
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
    pub(super) fn forward_normal_impl<M: Arith, const HP: usize>(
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
