//! The shifted Chebyshev basis on `[0, 1]`: `T_k(2τ − 1)`.
//!
//! Like the monomials `τ^k`, every `T_k(2τ − 1)` is bounded by 1 in absolute
//! value on `[0, 1]`, so the same bounds hold for a polynomial written in
//! either basis (`|p(τ)| ≤ Σ_k |c_k|`). As a basis for sums of squares it is
//! far better conditioned: the Gram matrix of `(1, τ, …, τ^d)` on `[0, 1]` is
//! the Hilbert matrix, whose condition number grows like `e^{3.5 d}`, while
//! the Chebyshev polynomials are orthogonal there (for the Chebyshev weight).
//!
//! Products follow `T_i T_j = (T_{i+j} + T_{|i−j|}) / 2`.

/// The product of two polynomials given by their coefficients in the basis.
pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        if x == 0.0 {
            continue;
        }
        for (j, &y) in b.iter().enumerate() {
            let h = 0.5 * x * y;
            out[i + j] += h;
            out[i.abs_diff(j)] += h;
        }
    }
    out
}

/// `m[k]`: the coefficients of `τ^k` in the basis, for `k = 0..=n`.
///
/// Each is non-negative and sums to 1 (the value at `τ = 1`): `τ = (T_0 + T_1)/2`, and a product
/// of polynomials with non-negative coefficients has non-negative coefficients. Converting
/// monomial coefficients is therefore a well-conditioned map (no cancellation beyond the input's).
pub fn monomial_columns(n: usize) -> Vec<Vec<f64>> {
    let tau = [0.5, 0.5];
    let mut cols: Vec<Vec<f64>> = vec![vec![1.0]];
    for k in 1..=n {
        let next = mul(&cols[k - 1], &tau);
        cols.push(next);
    }
    cols
}

/// The coefficients in the basis of the polynomial `Σ_k c_k τ^k`, by
/// Horner's scheme: `τ T_j = T_j / 2 + (T_{j+1} + T_{|j−1|}) / 4` has
/// non-negative weights summing to 1, so no step amplifies rounding.
pub fn from_monomial(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    let mut a = vec![0.0; n];
    let mut next = vec![0.0; n];
    // a = Σ_{k ≥ m} c_k τ^{k−m}, for m = n − 1 down to 0.
    for (len, &ck) in c.iter().enumerate().rev().map(|(m, ck)| (n - m, ck)) {
        // a ← τ · a (a has len − 1 coefficients), then + c_m.
        next[..len].iter_mut().for_each(|x| *x = 0.0);
        for j in 0..len - 1 {
            let x = a[j];
            next[j] += 0.5 * x;
            next[j + 1] += 0.25 * x;
            next[j.abs_diff(1)] += 0.25 * x;
        }
        next[0] += ck;
        std::mem::swap(&mut a, &mut next);
    }
    a
}

/// `Σ_k a_k T_k(2τ − 1)` by Clenshaw's recurrence.
pub fn eval(a: &[f64], tau: f64) -> f64 {
    let s = 2.0 * tau - 1.0;
    let (mut b1, mut b2) = (0.0, 0.0);
    for &ak in a.iter().skip(1).rev() {
        let b0 = ak + 2.0 * s * b1 - b2;
        b2 = b1;
        b1 = b0;
    }
    a.first().copied().unwrap_or(0.0) + s * b1 - b2
}
