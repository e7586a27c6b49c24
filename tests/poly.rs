//! Sparse multivariate polynomials: evaluation is the sum of its terms, each
//! `c · Π x_v^k` with `powi` powers, whatever the number of variables and the
//! exponents; composition substitutes polynomials for variables.

use deltalane::poly::Poly;

/// A deterministic pseudo-random sequence in [0, 1).
fn uniform(k: u64) -> f64 {
    let x = k.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(29) ^ 0x94D0_49BB_1331_11EB;
    (x.wrapping_mul(0xBF58_476D_1CE4_E5B9) >> 11) as f64 / (1u64 << 53) as f64
}

/// A polynomial with `terms` random terms over `nvars` variables, exponents up to `max_exp`.
fn random_poly(nvars: usize, terms: usize, max_exp: u8, seed: u64) -> Poly {
    let mut p = Poly::zero(nvars);
    for t in 0..terms as u64 {
        let e: Vec<u8> = (0..nvars as u64)
            .map(|v| (uniform(seed + 101 * t + v) * (max_exp as f64 + 1.0)) as u8)
            .collect();
        p.add_term(e, 4.0 * uniform(seed + 7 * t + 3) - 2.0);
    }
    p
}

fn term_by_term(p: &Poly, x: &[f64]) -> f64 {
    p.terms()
        .map(|(e, c)| {
            e.iter().zip(x).fold(
                c,
                |acc, (&k, &xi)| {
                    if k == 0 {
                        acc
                    } else {
                        acc * xi.powi(k as i32)
                    }
                },
            )
        })
        .sum()
}

#[test]
fn evaluation_is_the_sum_of_the_terms_bit_for_bit() {
    for (nvars, max_exp) in [(1, 3), (3, 4), (5, 8), (8, 11), (8, 15), (10, 6)] {
        for seed in 0..20u64 {
            let p = random_poly(nvars, 30, max_exp, 1000 * seed + nvars as u64);
            let x: Vec<f64> = (0..nvars as u64)
                .map(|v| 3.0 * uniform(seed * 31 + v + 5) - 1.5)
                .collect();
            assert_eq!(
                p.eval(&x).to_bits(),
                term_by_term(&p, &x).to_bits(),
                "{nvars} variables, exponents ≤ {max_exp}"
            );
        }
    }
}

#[test]
fn composition_substitutes_the_polynomials() {
    for seed in 0..10u64 {
        let p = random_poly(3, 12, 4, 77 * seed);
        let subs: Vec<Poly> = (0..3)
            .map(|i| random_poly(2, 3, 2, 500 + 13 * seed + i))
            .collect();
        let composed = p.compose(&subs);
        for k in 0..10u64 {
            let y = [
                uniform(seed * 97 + 2 * k) - 0.5,
                uniform(seed * 97 + 2 * k + 1) - 0.5,
            ];
            let inner: Vec<f64> = subs.iter().map(|s| s.eval(&y)).collect();
            let (direct, via) = (composed.eval(&y), p.eval(&inner));
            assert!(
                (direct - via).abs() <= 1e-9 * (1.0 + via.abs()),
                "{direct} vs {via}"
            );
        }
    }
}
