//! Limits on obstacle expressions: each bounds the time or memory of parsing
//! an expression, of its moments `E[P]`, `E[P²]`, or of planning with them,
//! and is checked by [`parse_expr`](super::parse_expr) before the work it
//! guards (sizes are estimated before a product or a power is expanded).

/// Longest expression accepted, in bytes. An obstacle is typed by hand (the
/// longest shipped expression has 91 characters); the limit bounds the
/// tokens the parser reads, and so the number of operations it performs.
pub const MAX_EXPR_LEN: usize = 10_000;

/// Deepest nesting of parentheses accepted, in levels. The parser descends
/// recursively, about 2 KiB of stack per level in a release build (100 levels
/// fit in 256 KiB, far below any thread's stack), so this bounds its stack:
/// 10,000 nested parentheses used to overflow it and kill the process.
/// Runs of unary signs (`- - -x1`) are read in a loop and not limited.
pub const MAX_NESTING: usize = 100;

/// Largest total degree of an expression in all its variables. Exponents are
/// stored in a byte per variable, and `E[P²]` doubles the degree: 2 · 64 = 128
/// fits, and it is also the highest raw moment of a parameter that is needed.
/// The same bound holds for every single variable's exponent.
pub const MAX_DEGREE: usize = 64;

/// Largest total degree of `P` in the planning variables `(x1, x2, t)`.
///
/// The planner substitutes each piece of the trajectory into `E[P]` and
/// `E[P]² − (1 − Δ) E[P²]` (degree 2d) as polynomials in the piece's end
/// points and local time (5 variables: up to C(2d + 5, 5) terms, 20,349 at
/// d = 8 and 3.4·10⁸ at d = 64), and certifies each piece with sum-of-squares
/// Gram matrices of size about d + 1. `deltalane plan` on one obstacle of
/// degree d (`eta1^d - ((x1 + 0.5 - t)^2 + (x2 - 0.1*eta2)^2)^(d/2)` and
/// similar, 2 pieces, shared 2-core machine) took 1–2 s at d = 2 and 4,
/// 2–8 s and under 100 MB at d = 6 and 8, 10–18 s and up to 230 MB at d = 10
/// and 12, 35 s and 290 MB at d = 16, more than 4 minutes and 1.5 GB at
/// d = 24; at d = 64 it did not finish. Degree 8 keeps one obstacle's plan
/// within seconds and leaves degree 4 and 6 obstacles accepted.
pub const MAX_PLANNING_DEGREE: usize = 8;

/// Largest number of terms any polynomial may have while an expression is
/// expanded, including `P²`, from which `E[P²]` is taken. Sizes are estimated
/// before expanding: a sum has at most the terms of both sides, a product
/// `a·b` at most `terms(a)·terms(b)`, a power `a^k` at most C(n + k − 1, k) for
/// `a` of `n` terms, `P²` at most `terms(P)·(terms(P) + 1)/2`, and none more
/// than the monomials of its degree in the variables it involves. A term
/// stores one exponent byte per scenario variable, so this bounds memory.
pub const MAX_TERMS: usize = 20_000;

/// Largest number of term-by-term multiplications the parser may perform for
/// one expression (every product and power it expands), plus the
/// `terms(P)²` that squaring `P` for `E[P²]` takes. This bounds the time of
/// parsing and of the moments: a million takes well under a second.
pub const MAX_TERM_PRODUCTS: usize = 1_000_000;
