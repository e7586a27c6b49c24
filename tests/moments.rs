//! Exact raw moments (seed §4.1 and Example B) against closed forms and sampling.

use deltalane::uncertainty::{CounterSampler, Distribution};

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + b.abs())
}

/// Known closed forms, computed by hand.
#[test]
fn moments_match_known_values() {
    // Uniform[0.3, 0.4]: E[η²] = (0.4³ − 0.3³)/(3·0.1) = 0.12333…
    let u = Distribution::Uniform {
        low: 0.3,
        high: 0.4,
    };
    assert!(close(u.raw_moments(2)[2], (0.064 - 0.027) / 0.3, 1e-14));
    // Normal(μ=1, σ=2): E[η⁴] = μ⁴ + 6μ²σ² + 3σ⁴ = 1 + 24 + 48 = 73.
    let n = Distribution::Normal {
        mean: 1.0,
        std: 2.0,
    };
    assert!(close(n.raw_moments(4)[4], 73.0, 1e-14));
    // Normal(0, 0.1): odd moments vanish, E[η⁶] = 15σ⁶.
    let n0 = Distribution::Normal {
        mean: 0.0,
        std: 0.1,
    };
    let m = n0.raw_moments(6);
    assert_eq!(m[3], 0.0);
    assert!(close(m[6], 15e-6, 1e-12));
    // Beta(3, 3): E[η] = 1/2, E[η²] = a(a+1)/((a+b)(a+b+1)) = 12/42.
    let b = Distribution::Beta { a: 3.0, b: 3.0 };
    assert!(close(b.raw_moments(2)[2], 12.0 / 42.0, 1e-14));
    // Gamma(shape 0.2, scale 0.8): E[η] = 0.16, E[η²] = k(k+1)θ² = 0.2·1.2·0.64.
    let g = Distribution::Gamma {
        shape: 0.2,
        scale: 0.8,
    };
    let mg = g.raw_moments(2);
    assert!(close(mg[1], 0.16, 1e-14));
    assert!(close(mg[2], 0.2 * 1.2 * 0.64, 1e-14));
    // Constant: v^k.
    assert_eq!(Distribution::Constant { value: 2.0 }.raw_moments(3)[3], 8.0);
}

/// The seed's Kummer-U closed form for the normal, `σ^α (−i√2)^α U(−α/2, 1/2, −μ²/(2σ²))`,
/// reduces for even α and μ = 0 to `σ^α (α − 1)!!`; the recursion must agree.
#[test]
fn normal_moments_match_double_factorial() {
    let sigma: f64 = 0.7;
    let d = Distribution::Normal {
        mean: 0.0,
        std: sigma,
    };
    let m = d.raw_moments(10);
    let mut df = 1.0;
    for k in (2..=10).step_by(2) {
        df *= (k - 1) as f64;
        assert!(close(m[k], sigma.powi(k as i32) * df, 1e-13), "order {k}");
    }
}

/// Every moment up to order 4 agrees with the sample mean of η^k within 5
/// standard errors (the sample standard error uses the exact moment of order 2k).
#[test]
fn moments_match_sampling() {
    let dists = [
        Distribution::Uniform {
            low: -0.1,
            high: 0.1,
        },
        Distribution::Normal {
            mean: 0.5,
            std: 0.1,
        },
        Distribution::Beta { a: 3.0, b: 3.0 },
        Distribution::Gamma {
            shape: 0.2,
            scale: 0.8,
        },
        Distribution::Gamma {
            shape: 3.0,
            scale: 2.0,
        },
    ];
    let sampler = CounterSampler::new(20261214);
    let n = 200_000u64;
    for d in dists {
        let exact = d.raw_moments(8);
        let mut sums = [0.0f64; 5];
        for k in 0..n {
            let x = sampler.sample(k, &[d])[0];
            for (p, s) in sums.iter_mut().enumerate() {
                *s += x.powi(p as i32);
            }
        }
        for k in 1..=4 {
            let mean = sums[k] / n as f64;
            let se = ((exact[2 * k] - exact[k] * exact[k]) / n as f64).sqrt();
            assert!(
                (mean - exact[k]).abs() <= 5.0 * se + 1e-15,
                "{}: order {k}: sample {mean}, exact {}, se {se}",
                d.describe(),
                exact[k]
            );
        }
    }
}

/// Sample k depends only on (seed, k).
#[test]
fn counter_sampler_is_order_independent() {
    let d = [
        Distribution::Normal {
            mean: 0.0,
            std: 1.0,
        },
        Distribution::Beta { a: 2.0, b: 5.0 },
    ];
    let s = CounterSampler::new(7);
    let forward: Vec<Vec<f64>> = (0..100).map(|k| s.sample(k, &d)).collect();
    let backward: Vec<Vec<f64>> = (0..100).rev().map(|k| s.sample(k, &d)).collect();
    for (k, v) in forward.iter().enumerate() {
        assert_eq!(v, &backward[99 - k]);
    }
    assert_ne!(s.sample(0, &d), CounterSampler::new(8).sample(0, &d));
}
