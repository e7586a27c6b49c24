//! The shifted Chebyshev basis `T_k(2τ − 1)` that certificates are written in: conversions and
//! products agree with the monomial polynomials at every point, every basis polynomial is
//! bounded by 1 on [0, 1] (what the certificate's residual bound needs), and polynomials of a
//! degree whose monomial Gram matrices are hopeless are certified and re-verified.

use deltalane::planner::sos::{reconstruct, Basis, Weight, BASIS};
use deltalane::planner::{certify, verify, ConstraintKind, ConstraintSet, PathConstraint};
use deltalane::poly::{chebyshev, Poly, UPoly, T};
use deltalane::trajectory::Trajectory;
use nalgebra::DMatrix;
use proptest::collection::vec;
use proptest::prelude::*;

proptest! {
    #[test]
    fn converted_coefficients_give_the_same_polynomial(
        c in vec(-10.0f64..10.0, 1..20),
        tau in 0.0f64..=1.0,
    ) {
        let a = chebyshev::from_monomial(&c);
        prop_assert_eq!(a.len(), c.len());
        let direct = UPoly::new(c.clone()).eval(tau);
        let scale = c.iter().map(|x| x.abs()).sum::<f64>().max(1.0);
        prop_assert!((chebyshev::eval(&a, tau) - direct).abs() <= 1e-12 * scale);
    }

    #[test]
    fn the_product_of_two_polynomials_is_their_pointwise_product(
        a in vec(-3.0f64..3.0, 1..12),
        b in vec(-3.0f64..3.0, 1..12),
        tau in 0.0f64..=1.0,
    ) {
        let ab = chebyshev::mul(&a, &b);
        prop_assert_eq!(ab.len(), a.len() + b.len() - 1);
        let want = chebyshev::eval(&a, tau) * chebyshev::eval(&b, tau);
        let scale = a.iter().map(|x| x.abs()).sum::<f64>() * b.iter().map(|x| x.abs()).sum::<f64>();
        prop_assert!((chebyshev::eval(&ab, tau) - want).abs() <= 1e-12 * scale.max(1.0));
    }

    /// The polynomial a certificate's Gram blocks stand for, `Σ_b w_b(τ) z_b(τ)ᵀ Q_b z_b(τ)`, is
    /// what verification compares with the constraint: computed point by point from `T_i(τ)`,
    /// `T_j(τ)` and the weight (no product rule), it agrees with the reconstructed coefficients.
    #[test]
    fn reconstructed_gram_blocks_are_the_weighted_quadratic_forms(
        sizes in vec(1usize..8, 1..4),
        weights in vec(0usize..4, 4),
        q in vec(-2.0f64..2.0, 64 * 4),
        tau in 0.0f64..=1.0,
        monomial in any::<bool>(),
    ) {
        let all = [Weight::One, Weight::TauOneMinusTau, Weight::Tau, Weight::OneMinusTau];
        let basis = if monomial { Basis::Monomial } else { Basis::Chebyshev };
        let blocks: Vec<(usize, Weight)> =
            sizes.iter().zip(&weights).map(|(&n, &w)| (n, all[w])).collect();
        let grams: Vec<DMatrix<f64>> = blocks
            .iter()
            .enumerate()
            .map(|(b, &(n, _))| DMatrix::from_fn(n, n, |i, j| q[64 * b + 8 * i.min(j) + i.max(j)]))
            .collect();
        let unit = |k: usize| -> f64 {
            match basis {
                Basis::Monomial => tau.powi(k as i32),
                Basis::Chebyshev => chebyshev::eval(&[vec![0.0; k], vec![1.0]].concat(), tau),
            }
        };
        let mut want = 0.0;
        let mut scale = 0.0;
        for ((n, w), g) in blocks.iter().zip(&grams) {
            let wt = UPoly::new(w.monomial()).eval(tau);
            for i in 0..*n {
                for j in 0..*n {
                    want += wt * g[(i, j)] * unit(i) * unit(j);
                    scale += g[(i, j)].abs();
                }
            }
        }
        let c = reconstruct(basis, &blocks, &grams);
        let got = match basis {
            Basis::Monomial => UPoly::new(c).eval(tau),
            Basis::Chebyshev => chebyshev::eval(&c, tau),
        };
        prop_assert!((got - want).abs() <= 1e-12 * scale.max(1.0), "{got} against {want}");
    }
}

#[test]
fn every_basis_polynomial_is_bounded_by_one_on_the_interval() {
    for k in 0..40 {
        let mut e = vec![0.0; k + 1];
        e[k] = 1.0;
        for j in 0..=1000 {
            let v = chebyshev::eval(&e, j as f64 / 1000.0);
            assert!(v.abs() <= 1.0 + 1e-12, "T_{k} = {v}");
        }
        // And T_k(1) = 1, T_k(−1) = (−1)^k: the bound is attained.
        assert!((chebyshev::eval(&e, 1.0) - 1.0).abs() < 1e-12);
        assert!((chebyshev::eval(&e, 0.0) - if k % 2 == 0 { 1.0 } else { -1.0 }).abs() < 1e-12);
    }
}

#[test]
fn monomials_have_nonnegative_coefficients_summing_to_one() {
    for (k, col) in chebyshev::monomial_columns(30).iter().enumerate() {
        assert!(col.iter().all(|&x| x >= 0.0), "τ^{k}: {col:?}");
        assert!((col.iter().sum::<f64>() - 1.0).abs() < 1e-12, "τ^{k}");
    }
}

/// `1.1 + T_n(2t − 1)`: its minimum on [0, 1] is 0.1 (at n interior points), while its largest
/// monomial coefficient is about `2^{2n−1}`. In monomials (Gram matrices and normalisation) its
/// certificate fails from degree 10 on (measured: margin −3.5·10⁻⁸ against a normalised minimum
/// of 1.5·10⁻⁸); in the Chebyshev basis it is certified up to degree 14. (At 16 the margin's
/// allowance for rounding, which grows with the sum of the monomial coefficients the trajectory
/// composition produces, about 10¹², exceeds γ.)
fn one_point_one_plus_chebyshev(n: usize) -> Poly {
    let s = Poly::var(3, T).scale(2.0).sub(&Poly::constant(3, 1.0));
    let (mut prev, mut cur) = (Poly::constant(3, 1.0), s.clone());
    for _ in 1..n {
        let next = s.mul(&cur).scale(2.0).sub(&prev);
        prev = cur;
        cur = next;
    }
    cur.add(&Poly::constant(3, 1.1))
}

#[test]
fn high_degree_polynomials_are_certified_in_the_chebyshev_basis() {
    assert_eq!(BASIS, Basis::Chebyshev);
    let still = Trajectory::uniform(0.0, 1.0, vec![[0.0, 0.0], [0.0, 0.0]]);
    for n in [8, 10, 12, 14] {
        let g = one_point_one_plus_chebyshev(n);
        let cs = ConstraintSet::new(
            vec![PathConstraint {
                obstacle: 0,
                factor: 0,
                kind: ConstraintKind::Mean,
                g,
                radius: None,
            }],
            1,
        );
        let mut cert = certify(&cs, &still).unwrap();
        let v = verify(&mut cert, &cs, &still);
        assert!(v.certified(), "degree {n}: {v:?}");
        // The certificate keeps most of γ = min/2: the Gram matrices are accurate.
        assert!(v.min_margin > 0.4 * v.min_exact, "degree {n}: {v:?}");
        // Normalised by its largest Chebyshev coefficient (1.1), the minimum is 0.1 / 1.1.
        assert!(
            (v.min_exact - 0.1 / 1.1).abs() < 1e-6,
            "degree {n}: {}",
            v.min_exact
        );
        // Read as monomial Gram matrices, the same numbers certify nothing.
        for e in &mut cert.entries {
            e.basis = Basis::Monomial;
        }
        let v = verify(&mut cert, &cs, &still);
        assert!(!v.certified(), "degree {n}, relabelled: {v:?}");
    }
}
