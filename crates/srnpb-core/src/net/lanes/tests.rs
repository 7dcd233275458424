//! The lanes against the one-piece pass, bit for bit.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::config::{Activation, Config, Encoding};
use crate::net::Workspace;

/// The lanes give each piece the one-piece pass's bits: loss, PB gradient and the running
/// sum of the weight gradients, over pieces of different lengths, warm-ups and closed-loop
/// stretches.
#[test]
fn each_lane_has_the_bits_of_the_one_piece_pass() {
    let configs = [
        Config::default(),
        Config {
            hidden: 10,
            hidden_activation: Activation::Logistic,
            output_activation: Activation::Logistic,
            residual: false,
            ..Config::default()
        },
        Config {
            hidden: 27,
            encoding: Encoding::Displacement,
            ..Config::default()
        },
        Config {
            hidden: 5,
            ..Config::default()
        },
    ];
    for (c, config) in configs.iter().enumerate() {
        let shape = Shape::new(config, 2);
        let mut net = Net::init(shape, 1.0, 3 + c as u64);
        if shape.skip.is_some() {
            // Output weights start at zero with a skip path; make them matter.
            let (v0, v1) = (shape.v_off(), shape.bo_off());
            let mut rng = ChaCha8Rng::seed_from_u64(c as u64);
            net.params_mut()[v0..v1]
                .iter_mut()
                .for_each(|x| *x = rng.random_range(-0.5..0.5));
            net.sync();
        }
        for count in [1, 3, 4, 5, LANES] {
            check(&net, count, 100 + c as u64);
        }
        // The plain flavour too (the only one on CPUs without AVX2).
        let mut plain = net.clone();
        plain.set_level(Level::Plain);
        check(&plain, LANES, 200 + c as u64);
    }
}

fn check(net: &Net, count: usize, seed: u64) {
    let s = net.shape;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // (steps, warm-up, first closed-loop step): about half the pieces teacher forced.
    let lens: Vec<(usize, usize, usize)> = (0..count)
        .map(|_| {
            let n = rng.random_range(1..40);
            let free = if rng.random_bool(0.5) {
                n
            } else {
                rng.random_range(0..n)
            };
            (n, rng.random_range(0..n.min(12)), free)
        })
        .collect();
    let rows: Vec<Vec<f64>> = lens
        .iter()
        .map(|(n, ..)| {
            (0..(n + 1) * s.n_in)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect()
        })
        .collect();
    let keeps: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            if !s.skip.is_some() {
                return Vec::new();
            }
            let mut k = vec![0.0; r.len() / s.n_in * s.n_out];
            for (row, kr) in r.chunks_exact(s.n_in).zip(k.chunks_exact_mut(s.n_out)) {
                s.skip.keep(row, kr);
            }
            k
        })
        .collect();
    let ps: Vec<Vec<f64>> = (0..count)
        .map(|_| (0..s.n_pb).map(|_| rng.random_range(-0.9..0.9)).collect())
        .collect();
    let c0 = vec![0.0; s.n_c];
    let cap = lens.iter().map(|l| l.0).max().unwrap();

    let mut ws = Workspace::new(&s, cap);
    let mut tmp = vec![0.0; s.n_params()];
    let mut want_grad = vec![0.0; s.n_params()];
    let mut want = Vec::new();
    for (((n, skip, free), r), p) in lens.iter().zip(&rows).zip(&ps) {
        let mut du = vec![0.0; s.n_pb];
        net.forward_closed(&mut ws, r, *n, *free, p, &c0);
        let sse = net.backward(&mut ws, &r[s.n_in..], *n, *skip, p, &mut du, Some(&mut tmp));
        want_grad.iter_mut().zip(&tmp).for_each(|(a, b)| *a += b);
        want.push((sse, du));
    }

    let lanes: Vec<Lane> = (0..count)
        .map(|i| Lane {
            rows: &rows[i],
            keeps: &keeps[i],
            n: lens[i].0,
            skip: lens[i].1,
            free: lens[i].2,
            p: &ps[i],
        })
        .collect();
    let mut lws = LaneWorkspace::new(&s, cap);
    let (mut sse, mut du) = (vec![0.0; count], vec![0.0; count * s.n_pb]);
    let mut grad = vec![0.0; s.n_params()];
    // Twice, so stale buffers from the first pass would show.
    for _ in 0..2 {
        grad.fill(0.0);
        let (sse, du, grad) = (&mut sse[..], &mut du[..], &mut grad[..]);
        backprop(
            net,
            &mut lws,
            Pass {
                lanes: &lanes,
                c0: &c0,
                sse,
                du,
                grad,
            },
        );
    }
    for (l, (sse_w, du_w)) in want.iter().enumerate() {
        assert_eq!(sse[l].to_bits(), sse_w.to_bits(), "sse of lane {l}");
        assert_eq!(
            &du[l * s.n_pb..(l + 1) * s.n_pb],
            &du_w[..],
            "du of lane {l}"
        );
    }
    let differ = grad
        .iter()
        .zip(&want_grad)
        .filter(|(a, b)| a.to_bits() != b.to_bits())
        .count();
    assert_eq!(differ, 0, "gradient entries differing of {}", grad.len());
}
