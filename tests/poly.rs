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

// ---------------------------------------------------------------------------
// The expression parser's limits (`deltalane::poly::limits`). Each input
// below used to crash the process, hang or give infinite coefficients.

mod expression_limits {
    use std::path::Path;
    use std::time::{Duration, Instant};

    use deltalane::poly::limits::{
        MAX_DEGREE, MAX_EXPR_LEN, MAX_NESTING, MAX_PLANNING_DEGREE, MAX_TERMS, MAX_TERM_PRODUCTS,
    };
    use deltalane::poly::{parse_expr, ExprError, Poly};
    use deltalane::scenario::Scenario;

    /// x1, x2, t and five parameters.
    const NAMES: [&str; 8] = ["x1", "x2", "t", "eta1", "eta2", "eta3", "eta4", "eta5"];

    fn parse(src: &str) -> Result<Poly, ExprError> {
        parse_expr(
            src,
            NAMES.len(),
            &|s| NAMES.iter().position(|n| *n == s),
            &NAMES,
        )
    }

    /// The error of an expression that must be refused.
    fn refused(src: &str) -> ExprError {
        match parse(src) {
            Ok(p) => panic!("{src:.60} was accepted: {} terms", p.n_terms()),
            Err(e) => e,
        }
    }

    /// Runs `f` on a thread with a 1 MiB stack (the parser must not need more).
    fn on_small_stack<R: Send + 'static>(f: impl FnOnce() -> R + Send + 'static) -> R {
        std::thread::Builder::new()
            .stack_size(1 << 20)
            .spawn(f)
            .unwrap()
            .join()
            .unwrap()
    }

    /// Parameters `names` (each Normal(0, 0.1)) and one obstacle `expr`, as a scenario file.
    fn scenario_with(names: &[String], expr: &str) -> String {
        let params: String = names
            .iter()
            .map(|n| format!("{n} = {{ dist = \"normal\", mean = 0.0, std = 0.1 }}\n"))
            .collect();
        format!(
            "name = \"limits\"\n[horizon]\nt0 = 0.0\ntf = 1.0\n[ego]\nstart = [1.0, -1.0]\n\
             goal = [-1.0, 1.0]\n[planner]\ndelta = 0.1\nsegments = 2\n[parameters]\n{params}\
             [[obstacle]]\nname = \"disk\"\nexpr = \"{expr}\"\n"
        )
    }

    /// The loader's message for a scenario whose only obstacle is `expr`
    /// (over eta1, eta2), which must be refused within `seconds`.
    fn loader_refuses(expr: &str, seconds: u64) -> String {
        let names = ["eta1".to_string(), "eta2".to_string()];
        loader_refuses_with(&names, expr, seconds)
    }

    fn loader_refuses_with(names: &[String], expr: &str, seconds: u64) -> String {
        let text = scenario_with(names, expr);
        let start = Instant::now();
        let result = Scenario::from_toml_str(&text, Path::new("limits.toml"));
        let took = start.elapsed();
        assert!(
            took < Duration::from_secs(seconds),
            "took {took:?} to refuse {expr:.60}"
        );
        result
            .expect_err("the expression should be refused")
            .to_string()
    }

    #[test]
    fn ten_thousand_nested_parentheses_are_refused_not_a_stack_overflow() {
        // Used to overflow the stack (exit 139) in `scenario check`, `plan`
        // and `deltalane.load_scenario`, killing the Python interpreter.
        let deep = format!("{}x1{}", "(".repeat(10_000), ")".repeat(10_000));
        let msg = loader_refuses(&deep, 5);
        assert!(
            msg.contains(&format!(
                "obstacle[0] 'disk'.expr, column 1: the expression is 20002 bytes long; \
                 at most {MAX_EXPR_LEN} are accepted"
            )),
            "{msg:.300}"
        );
    }

    #[test]
    fn nesting_within_the_length_limit_is_refused_at_the_first_parenthesis_too_deep() {
        // 4,999 levels fit in MAX_EXPR_LEN and would need several MiB of stack.
        let n = (MAX_EXPR_LEN - 2) / 2;
        let e = on_small_stack(move || {
            parse_expr(
                &format!("{}x1{}", "(".repeat(n), ")".repeat(n)),
                3,
                &|s| ["x1", "x2", "t"].iter().position(|v| *v == s),
                &["x1", "x2", "t"],
            )
            .unwrap_err()
        });
        assert_eq!(e.column, MAX_NESTING + 1);
        assert_eq!(
            e.message,
            format!("parentheses nested deeper than {MAX_NESTING} levels")
        );
    }

    #[test]
    fn nesting_up_to_the_limit_is_accepted() {
        let n = MAX_NESTING;
        let p = on_small_stack(move || {
            parse_expr(
                &format!("{}x1 - 1{}^2", "(".repeat(n), ")".repeat(n)),
                3,
                &|s| ["x1", "x2", "t"].iter().position(|v| *v == s),
                &["x1", "x2", "t"],
            )
        })
        .unwrap();
        // (x1 − 1)² = x1² − 2 x1 + 1.
        assert_eq!(p.eval(&[3.0, 0.0, 0.0]), 4.0);
    }

    #[test]
    fn twenty_thousand_leading_minus_signs_are_refused_not_a_stack_overflow() {
        // Used to overflow the stack like the nested parentheses.
        let msg = loader_refuses(&format!("{}x1", "-".repeat(20_000)), 5);
        assert!(
            msg.contains("column 1: the expression is 20002 bytes long"),
            "{msg:.300}"
        );
    }

    #[test]
    fn runs_of_unary_signs_are_read_in_a_loop() {
        // 9,990 signs, within MAX_EXPR_LEN.
        let p = on_small_stack(|| parse(&format!("{}x1 - x2", "-+".repeat(4_995))).unwrap());
        let q = parse("-x1 - x2").unwrap();
        assert_eq!(p, q, "4,995 minus signs negate x1");
        let p = parse(&format!("{}x1", "-".repeat(9_998))).unwrap();
        assert_eq!(p, parse("x1").unwrap());
    }

    #[test]
    fn the_degree_in_x1_x2_t_is_limited() {
        // `eta1^2 - x1^64 - x2^2` passed `scenario check`, then `plan` ran for
        // minutes past 1 GB composing degree-128 moments with the pieces.
        let msg = loader_refuses("eta1^2 - x1^64 - x2^2", 5);
        assert!(
            msg.contains(&format!(
                "obstacle[0] 'disk'.expr, column 13: the degree in x1, x2 and t is 64; \
                 the planner accepts at most {MAX_PLANNING_DEGREE}"
            )),
            "{msg}"
        );
        // Degree 4 and 6 obstacles (a superellipse, a quartic path) and the
        // limit itself are accepted; one more is refused, at its operator.
        for ok in [
            "eta1^4 - x1^4 - x2^4",
            "eta1^2 - (x1 - t^3 - eta2)^2 - x2^2",
            "eta1^8 - ((x1 + 0.5 - t)^2 + x2^2)^4",
        ] {
            parse(ok).unwrap_or_else(|e| panic!("{ok}: {e}"));
        }
        let e = refused("eta1^2 - x1^4 * t^5");
        assert_eq!(e.column, 15, "{e}");
        assert!(e.message.contains("is 9"), "{e}");
        // Every variable counts, and only the degree of P matters.
        assert_eq!(refused("1 - x1^3 * x2^3 * t^3").column, 17);
        assert_eq!(
            parse("x1^10 - x1^10 + x2^2").unwrap(),
            parse("x2^2").unwrap()
        );
    }

    #[test]
    fn parameters_may_have_any_degree_up_to_the_byte_limit() {
        let p = parse(&format!("eta1^{MAX_DEGREE} - x1^2")).unwrap();
        assert_eq!(p.degree_in(3), MAX_DEGREE);
        let e = refused(&format!("eta1^{} - x1^2", MAX_DEGREE + 1));
        assert_eq!(e.column, 6);
        assert!(e.message.contains("at most 64"), "{e}");
        assert!(refused("eta1^40 * eta2^40 - x1")
            .message
            .contains("degree exceed 64"));
    }

    #[test]
    fn a_power_is_refused_by_its_term_count_before_it_is_expanded() {
        // Used to hang both `check` and `plan`: (5 terms)^24 has
        // C(5 + 24 − 1, 24) = 20,475 terms, and its square ~10⁸ products.
        let msg = loader_refuses("eta1^2 - (x1+x2+t+eta1+eta2)^24", 2);
        assert!(
            msg.contains(&format!(
                "column 30: this power would have up to 20475 terms; at most {MAX_TERMS} are accepted"
            )),
            "{msg}"
        );
        // The same power over parameters only, where the degree allows it.
        let e = refused("(eta1+eta2+eta3+eta4+eta5)^24 - x1^2");
        assert_eq!(
            (e.column, e.message.contains("20475 terms")),
            (28, true),
            "{e}"
        );
    }

    #[test]
    fn a_product_is_refused_by_its_term_count_before_it_is_expanded() {
        // Each factor has C(14, 4) = 1001 terms; the product at most
        // min(1001², C(20 + 5, 5) = 53,130) terms.
        let f = "(eta1+eta2+eta3+eta4+eta5)^10";
        let e = refused(&format!("{f}*{f} - x1"));
        assert_eq!(e.column, 30, "{e}");
        assert!(
            e.message
                .contains("this product would have up to 53130 terms"),
            "{e}"
        );
    }

    #[test]
    fn the_total_work_of_an_expansion_is_bounded() {
        // 400 powers each within the term limit: refused once the
        // multiplications add up past MAX_TERM_PRODUCTS, in well under a second.
        let src = vec!["(eta1+eta2+eta3)^30"; 400].join(" + ") + " - x1^2";
        let start = Instant::now();
        let e = refused(&src);
        assert!(
            start.elapsed() < Duration::from_secs(3),
            "{:?}",
            start.elapsed()
        );
        assert!(
            e.message
                .contains(&format!("past {MAX_TERM_PRODUCTS} multiplications")),
            "{e}"
        );
    }

    /// The error of `expr` over the variables x1, x2, t and `params`.
    fn refused_over(params: &[String], expr: &str) -> ExprError {
        let names: Vec<&str> = ["x1", "x2", "t"]
            .into_iter()
            .chain(params.iter().map(String::as_str))
            .collect();
        let lookup = |s: &str| names.iter().position(|n| *n == s);
        match parse_expr(expr, names.len(), &lookup, &names) {
            Ok(p) => panic!("{expr:.60} was accepted: {} terms", p.n_terms()),
            Err(e) => e,
        }
    }

    #[test]
    fn two_thousand_parameters_in_one_expression_are_refused_before_the_work() {
        // `eta0 + … + eta1999` (each declared) used to pass 4 GB: P has 2,001
        // terms of 2,003 exponent bytes, P² for E[P²] about 2·10⁶ of them.
        // The loader refuses the declarations first (at most 64 parameters) …
        let names: Vec<String> = (0..2000).map(|i| format!("eta{i}")).collect();
        let expr = names.join(" + ") + " - x1^2";
        let msg = loader_refuses_with(&names, &expr, 5);
        assert!(
            msg.contains("parameters: 2000 declared, expected at most 64"),
            "{msg:.300}"
        );
        // … and the parser alone refuses the expression by its length …
        let start = Instant::now();
        let e = refused_over(&names, &expr);
        assert!(
            e.message.contains("the expression is 18894 bytes long"),
            "{e:.300}"
        );
        // … and, within the length limit, by the size of P².
        let names: Vec<String> = (0..1500).map(|i| format!("p{i}")).collect();
        let e = refused_over(&names, &(names.join("+") + "-x1^2"));
        assert_eq!(e.column, 1, "{e:.300}");
        assert!(
            e.message.contains(&format!(
                "the square of the expression's 1501 terms (for E[P^2]) would have \
                 up to 1127251 terms; at most {MAX_TERMS} are accepted"
            )),
            "{e:.300}"
        );
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "{:?}",
            start.elapsed()
        );
    }

    #[test]
    fn every_literal_and_every_coefficient_is_finite() {
        // Both used to be accepted, giving P = inf·x1 and inf·x2².
        let msg = loader_refuses("1e400*x1", 2);
        assert!(
            msg.contains("obstacle[0] 'disk'.expr, column 1: the number 1e400 is too large"),
            "{msg}"
        );
        let msg = loader_refuses("1e308*1e308*x2^2", 2);
        assert!(
            msg.contains("column 6: this product overflows: a coefficient exceeds"),
            "{msg}"
        );
        assert_eq!(refused("1e308*x1 + 1e308*x1").column, 10);
        assert_eq!(refused("(1e200*x1)^2").column, 12);
        // E[P²] needs the squares of the coefficients.
        let e = refused("1e200*x1 - x2");
        assert_eq!(e.column, 1);
        assert!(e.message.contains("coefficients are too large"), "{e}");
        // Large but usable coefficients stay accepted.
        parse("1e150*x1 - 1e-300*x2").unwrap();
    }
}

/// `compose_upoly` (what certificates and the planner compose a constraint
/// with a piece by) gives the polynomial in σ whose value is `g` at the
/// substituted point, for substitutes of any degree.
#[test]
fn composition_with_univariate_polynomials_is_evaluation_along_them() {
    use deltalane::poly::UPoly;
    use deltalane::trajectory::compose_upoly;
    for seed in 0..20u64 {
        let g = random_poly(3, 15, 4, 31 * seed + 7);
        let subs: [UPoly; 3] = std::array::from_fn(|v| {
            let degree = 1 + (seed as usize + v) % 3;
            UPoly::new(
                (0..=degree)
                    .map(|k| 2.0 * uniform(seed * 211 + 17 * v as u64 + k as u64) - 1.0)
                    .collect(),
            )
        });
        let p = compose_upoly(&g, &subs);
        for k in 0..12 {
            let s = k as f64 / 11.0;
            let x: Vec<f64> = subs.iter().map(|q| q.eval(s)).collect();
            let (along, direct) = (p.eval(s), g.eval(&x));
            assert!(
                (along - direct).abs() <= 1e-11 * (1.0 + direct.abs()),
                "seed {seed}, σ = {s}: {along} vs {direct}"
            );
        }
    }
}
