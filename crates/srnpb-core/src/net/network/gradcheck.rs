//! Exact-gradient checks: BPTT (teacher-forced and closed-loop) and the forward-mode PB Jacobian
//! against central differences.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::config::Activation;

struct Case {
    net: Net,
    inputs: Vec<f64>,
    targets: Vec<f64>,
    u: Vec<f64>,
    c0: Vec<f64>,
    n: usize,
    skip: usize,
    /// First step fed its previous output (>= n: teacher-forced).
    free: usize,
}

fn random_case(seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let acts = [Activation::Logistic, Activation::Tanh];
    let outs = [Activation::Logistic, Activation::Tanh, Activation::Linear];
    let rnnpb = seed % 3 == 2;
    // 40 pads past the widest layer whose gradients are summed in registers: the packed path.
    let n_h = [1, 3, 5, 8, 13, 40][rng.random_range(0..6)];
    let shape = Shape {
        n_in: rng.random_range(1..4),
        n_h,
        n_c: if rnnpb { rng.random_range(1..5) } else { n_h },
        n_pb: rng.random_range(1..4),
        n_out: 0,
        rnnpb,
        hidden: acts[(seed % 2) as usize],
        out: outs[(seed / 2 % 3) as usize],
        squash: acts[(seed / 6 % 2) as usize],
        skip: Skip::None,
    };
    let shape = Shape {
        n_out: shape.n_in,
        ..shape
    };
    let mut net = Net::init(shape, 1.5, seed);
    for b in &mut net.params_mut()[shape.bh_off()..shape.v_off()] {
        *b = rng.random_range(-0.5..0.5);
    }
    net.sync();
    let n = rng.random_range(1..9);
    let mut data = |k: usize| {
        (0..k)
            .map(|_| rng.random_range(-1.0..1.0))
            .collect::<Vec<f64>>()
    };
    Case {
        inputs: data(n * shape.n_in),
        targets: data(n * shape.n_out),
        u: data(shape.n_pb),
        c0: data(shape.n_c),
        net,
        n,
        skip: if seed % 4 == 3 { n / 2 } else { 0 },
        free: n,
    }
}

/// A random case with linear outputs and a skip path (the step, or the egocentric turn on two
/// coordinates), its output weights nonzero so both paths carry gradient.
fn residual_case(seed: u64) -> Case {
    let c = closed_case(seed);
    let two = c.net.shape.n_in == 2;
    let shape = Shape {
        out: Activation::Linear,
        skip: if two && seed.is_multiple_of(2) {
            // The frame turn of a heading smoothing in (0, 1]; a = 1 is the old (|z|, 0).
            let a = [1.0, 0.2, 0.5, 0.05][(seed / 2 % 4) as usize];
            Skip::Turn {
                c: (1.0 - a) * std::f64::consts::SQRT_2,
                a,
            }
        } else {
            Skip::Step
        },
        ..c.net.shape
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5e5);
    let mut params = c.net.params().to_vec();
    for v in &mut params[shape.v_off()..] {
        *v = rng.random_range(-0.5..0.5);
    }
    Case {
        net: Net::from_params(shape, params),
        ..c
    }
}

/// A random case whose steps from a random one on feed back their output.
fn closed_case(seed: u64) -> Case {
    let c = random_case(seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x00c1_05ed);
    let free = rng.random_range(0..=c.n);
    Case { free, ..c }
}

fn squash(net: &Net, u: &[f64]) -> Vec<f64> {
    let mut p = vec![0.0; u.len()];
    net.squash(u, &mut p);
    p
}

/// Half the sum of squared errors, the quantity BPTT differentiates.
fn energy(c: &Case, net: &Net, u: &[f64]) -> f64 {
    let mut ws = Workspace::new(&net.shape, c.n);
    let p = squash(net, u);
    net.forward_closed(&mut ws, &c.inputs, c.n, c.free, &p, &c.c0);
    let mut du = vec![0.0; u.len()];
    0.5 * net.backward(&mut ws, &c.targets, c.n, c.skip, &p, &mut du, None)
}

fn rel_err(a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs());
    if scale < 1e-7 {
        (a - b).abs() / 1e-7
    } else {
        (a - b).abs() / scale
    }
}

/// Central difference with the five-point stencil: truncation error O(h⁴) lets h be large
/// enough that rounding noise stays far below the 1e-6 tolerance.
fn five_point(f: impl Fn(f64) -> f64) -> f64 {
    let h = 1e-3;
    (f(-2.0 * h) - 8.0 * f(-h) + 8.0 * f(h) - f(2.0 * h)) / (12.0 * h)
}

/// BPTT's gradient (weights and PB internal values) against five-point differences of
/// [`energy`] over 60 cases; panics past a relative error of 1e-6.
#[allow(clippy::needless_range_loop)] // i indexes the parameters and their perturbation alike
fn check_bptt(case: fn(u64) -> Case) {
    let mut worst = (0.0f64, 0u64, "");
    for seed in 0..60 {
        let c = case(seed);
        let s = c.net.shape;
        let p = squash(&c.net, &c.u);
        let mut ws = Workspace::new(&s, c.n);
        c.net
            .forward_closed(&mut ws, &c.inputs, c.n, c.free, &p, &c.c0);
        let mut du = vec![0.0; s.n_pb];
        let mut grad = vec![f64::NAN; s.n_params()];
        c.net.backward(
            &mut ws,
            &c.targets,
            c.n,
            c.skip,
            &p,
            &mut du,
            Some(&mut grad),
        );
        for i in 0..s.n_params() {
            let fd = five_point(|d| {
                let mut net = c.net.clone();
                net.params_mut()[i] += d;
                net.sync();
                energy(&c, &net, &c.u)
            });
            let group = if i < s.bh_off() {
                "W"
            } else if i < s.v_off() {
                "b_h"
            } else if i < s.bo_off() {
                "V"
            } else {
                "b_o"
            };
            let e = rel_err(grad[i], fd);
            if e > 1e-6 {
                eprintln!(
                    "seed {seed} {group} #{i}: bptt {:e} fd {fd:e} shape {s:?}",
                    grad[i]
                );
            }
            if e > worst.0 {
                worst = (e, seed, group);
            }
        }
        for k in 0..s.n_pb {
            let fd = five_point(|d| {
                let mut u = c.u.clone();
                u[k] += d;
                energy(&c, &c.net, &u)
            });
            let e = rel_err(du[k], fd);
            if e > worst.0 {
                worst = (e, seed, "PB u");
            }
        }
    }
    eprintln!(
        "worst relative gradient error {:e} (seed {}, {})",
        worst.0, worst.1, worst.2
    );
    assert!(
        worst.0 < 1e-6,
        "worst relative error {:e} (seed {}, group {})",
        worst.0,
        worst.1,
        worst.2
    );
}

#[test]
fn bptt_matches_central_differences() {
    check_bptt(random_case);
}

#[test]
fn closed_loop_bptt_matches_central_differences() {
    check_bptt(closed_case);
}

#[test]
fn residual_bptt_matches_central_differences() {
    check_bptt(residual_case);
}

#[test]
fn an_untrained_residual_network_outputs_its_skip_path() {
    let c = random_case(4);
    let shape = Shape {
        out: Activation::Linear,
        skip: Skip::Step,
        ..c.net.shape
    };
    let net = Net::init(shape, 1.0, 4);
    let p = squash(&net, &c.u);
    let mut ws = Workspace::new(&shape, c.n);
    net.forward(&mut ws, &c.inputs, c.n, &p, &c.c0);
    for t in 0..c.n {
        assert_eq!(
            ws.out(&shape, t),
            &c.inputs[t * shape.n_in..(t + 1) * shape.n_in]
        );
    }
}

#[test]
fn precomputed_keeps_give_the_same_bits_as_the_skip_path() {
    let mut turns = 0;
    for seed in 0..64 {
        let c = residual_case(seed);
        let s = c.net.shape;
        turns += usize::from(matches!(s.skip, Skip::Turn { .. }));
        let mut keeps = vec![f64::NAN; c.n * s.n_out];
        for (z, k) in c.inputs.chunks(s.n_in).zip(keeps.chunks_mut(s.n_out)) {
            s.skip.keep(z, k);
        }
        let p = squash(&c.net, &c.u);
        let (mut a, mut b) = (Workspace::new(&s, c.n), Workspace::new(&s, c.n));
        c.net.forward(&mut a, &c.inputs, c.n, &p, &c.c0);
        c.net
            .forward_kept(&mut b, &c.inputs, &keeps, c.n, &p, &c.c0);
        let bits = |w: &Workspace| w.o.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "seed {seed}");
        // The given keeps are what is added, not recomputed ones.
        keeps[0] += 1.0;
        c.net
            .forward_kept(&mut b, &c.inputs, &keeps, c.n, &p, &c.c0);
        assert!((b.o[0] - a.o[0] - 1.0).abs() < 1e-12, "seed {seed}");
    }
    assert!(turns >= 4, "{turns} cases with the egocentric turn");
}

#[test]
fn closed_loop_feeds_outputs_back_and_teacher_forcing_is_the_limit() {
    let c = random_case(5);
    let s = c.net.shape;
    let p = squash(&c.net, &c.u);
    let run = |free: usize| {
        let mut ws = Workspace::new(&s, c.n);
        c.net
            .forward_closed(&mut ws, &c.inputs, c.n, free, &p, &c.c0);
        ws
    };
    let (mut teacher, closed) = (Workspace::new(&s, c.n), run(1));
    c.net.forward(&mut teacher, &c.inputs, c.n, &p, &c.c0);
    assert_eq!(run(c.n).o, teacher.o);
    assert_eq!(closed.z[..s.n_in], c.inputs[..s.n_in]);
    for t in 1..c.n {
        assert_eq!(
            closed.z[t * s.n_z()..t * s.n_z() + s.n_in],
            *closed.out(&s, t - 1)
        );
    }
}

#[test]
fn pb_normal_equations_match_bptt_and_differences() {
    let h = 1e-6;
    for seed in 0..120 {
        let c = if seed < 60 {
            random_case(seed)
        } else {
            Case {
                free: usize::MAX,
                ..residual_case(seed)
            }
        };
        let s = c.net.shape;
        let p = squash(&c.net, &c.u);
        let mut ws = Workspace::new(&s, c.n);
        c.net.forward(&mut ws, &c.inputs, c.n, &p, &c.c0);
        let mut jtj = vec![0.0; s.n_pb * s.n_pb];
        let mut jte = vec![0.0; s.n_pb];
        c.net
            .pb_normal_equations(&mut ws, &c.targets, c.n, c.skip, &p, &mut jtj, &mut jte);
        let mut du = vec![0.0; s.n_pb];
        c.net
            .backward(&mut ws, &c.targets, c.n, c.skip, &p, &mut du, None);
        for k in 0..s.n_pb {
            assert!(
                rel_err(jte[k], du[k]) < 1e-9,
                "seed {seed}: Jᵀe {} vs BPTT {}",
                jte[k],
                du[k]
            );
        }
        // Jacobian of all outputs by central differences, then JᵀJ.
        let outputs = |u: &[f64]| {
            let mut ws = Workspace::new(&s, c.n);
            c.net
                .forward(&mut ws, &c.inputs, c.n, &squash(&c.net, u), &c.c0);
            (c.skip..c.n)
                .flat_map(|t| ws.out(&s, t).to_vec())
                .collect::<Vec<f64>>()
        };
        let cols: Vec<Vec<f64>> = (0..s.n_pb)
            .map(|k| {
                let (mut up, mut um) = (c.u.clone(), c.u.clone());
                up[k] += h;
                um[k] -= h;
                outputs(&up)
                    .iter()
                    .zip(outputs(&um))
                    .map(|(a, b)| (a - b) / (2.0 * h))
                    .collect()
            })
            .collect();
        for k in 0..s.n_pb {
            for l in 0..s.n_pb {
                let fd: f64 = cols[k].iter().zip(&cols[l]).map(|(a, b)| a * b).sum();
                let e = rel_err(jtj[k * s.n_pb + l], fd);
                assert!(
                    e < 1e-6,
                    "seed {seed}: JᵀJ[{k},{l}] {} vs {fd} (rel {e:e})",
                    jtj[k * s.n_pb + l]
                );
            }
        }
    }
}

#[test]
fn the_fused_pass_gives_the_bits_of_the_forward_and_normal_equations() {
    let mut fused = 0;
    for seed in 0..96 {
        let c = if seed % 2 == 0 {
            random_case(seed)
        } else {
            residual_case(seed)
        };
        // Widths the fused pass runs (hp 24 and 32) besides random_case's 1-13 and 40.
        let wide = [20, 27, 32][(seed / 2 % 3) as usize];
        let c = if seed % 5 == 4 && !c.net.shape.rnnpb {
            let shape = Shape {
                n_h: wide,
                n_c: wide,
                ..c.net.shape
            };
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xf05e);
            let c0 = (0..wide).map(|_| rng.random_range(-1.0..1.0)).collect();
            Case {
                net: Net::init(shape, 1.5, seed),
                c0,
                ..c
            }
        } else {
            c
        };
        let s = c.net.shape;
        fused += usize::from(!s.rnnpb && in_registers(s.hp()));
        let mut keeps = vec![];
        if seed % 4 == 1 {
            keeps = vec![0.0; c.n * s.n_out];
            for (z, k) in c.inputs.chunks(s.n_in).zip(keeps.chunks_mut(s.n_out)) {
                s.skip.keep(z, k);
            }
        }
        let p = squash(&c.net, &c.u);
        for level in [Level::Plain, super::kernels::level()] {
            let mut net = c.net.clone();
            net.set_level(level);
            let (mut jtj, mut jte) = (vec![0.0; s.n_pb * s.n_pb], vec![0.0; s.n_pb]);
            let (mut jtj2, mut jte2) = (jtj.clone(), jte.clone());
            let (mut a, mut b) = (Workspace::new(&s, c.n), Workspace::new(&s, c.n));
            net.forward_kept(&mut a, &c.inputs, &keeps, c.n, &p, &c.c0);
            let sse =
                net.pb_normal_equations(&mut a, &c.targets, c.n, c.skip, &p, &mut jtj, &mut jte);
            let sse2 = net.forward_normal_equations(
                &mut b, &c.inputs, &keeps, c.n, c.skip, &p, &c.c0, &c.targets, &mut jtj2, &mut jte2,
            );
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let at = format!("seed {seed}, {level:?}");
            assert_eq!(sse.to_bits(), sse2.to_bits(), "{at}: error");
            assert_eq!(bits(&jtj), bits(&jtj2), "{at}: JᵀJ");
            assert_eq!(bits(&jte), bits(&jte2), "{at}: Jᵀe");
            assert_eq!(bits(&a.h), bits(&b.h), "{at}: hidden");
            assert_eq!(bits(&a.o), bits(&b.o), "{at}: outputs");
            assert_eq!(bits(&a.z), bits(&b.z), "{at}: inputs");
        }
    }
    assert!(fused >= 40, "{fused} cases ran the fused pass");
}
