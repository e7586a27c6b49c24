//! A small builder for conic programs solved by Clarabel:
//! `minimise qᵀx  s.t.  A x + s = b,  s ∈ K` with K a product of zero,
//! non-negative, second-order and PSD-triangle cones (in that order).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// One linear row `Σ a_k x_{i_k}` with its right-hand side.
#[derive(Debug, Clone, Default)]
pub struct Row {
    pub terms: Vec<(usize, f64)>,
    pub rhs: f64,
}

impl Row {
    pub fn new(terms: Vec<(usize, f64)>, rhs: f64) -> Self {
        Self { terms, rhs }
    }
}

/// A conic program under construction.
#[derive(Debug, Clone, Default)]
pub struct Conic {
    pub q: Vec<f64>,
    eq: Vec<Row>,
    le: Vec<Row>,
    soc: Vec<Vec<Row>>,
    psd: Vec<(usize, Vec<usize>)>,
}

/// The outcome of a solve.
#[derive(Debug, Clone)]
pub struct ConicSolution {
    pub status: SolverStatus,
    pub x: Vec<f64>,
    pub objective: f64,
    pub iterations: u32,
}

impl ConicSolution {
    /// Solved to full or reduced accuracy.
    pub fn ok(&self) -> bool {
        matches!(
            self.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        )
    }
}

impl Conic {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `n` variables with zero cost; returns the index of the first.
    pub fn add_vars(&mut self, n: usize) -> usize {
        let first = self.q.len();
        self.q.resize(first + n, 0.0);
        first
    }

    pub fn nvars(&self) -> usize {
        self.q.len()
    }

    /// `Σ a x = rhs`.
    pub fn eq(&mut self, row: Row) {
        self.eq.push(row);
    }

    /// `Σ a x ≤ rhs`.
    pub fn le(&mut self, row: Row) {
        self.le.push(row);
    }

    /// `‖(r_1 … r_n)‖ ≤ r_0` where row k is the affine expression `rhs_k − Σ a x`
    /// (Clarabel's slack convention: `s = b − A x ∈ SOC`).
    pub fn soc(&mut self, rows: Vec<Row>) {
        self.soc.push(rows);
    }

    /// The `n × n` symmetric matrix whose scaled upper triangle (column by
    /// column, off-diagonals × √2) is the variables `vars` is PSD.
    pub fn psd(&mut self, n: usize, vars: Vec<usize>) {
        debug_assert_eq!(vars.len(), n * (n + 1) / 2);
        self.psd.push((n, vars));
    }

    /// Whether `x` satisfies every equality and inequality row (to `tol`,
    /// relative to each row's scale); cones other than these are not checked.
    pub fn satisfied(&self, x: &[f64], tol: f64) -> bool {
        let value = |r: &Row| {
            r.terms
                .iter()
                .map(|&(j, a)| a * x.get(j).copied().unwrap_or(0.0))
                .sum::<f64>()
        };
        let scale =
            |r: &Row| 1.0 + r.rhs.abs() + r.terms.iter().map(|&(_, a)| a.abs()).sum::<f64>();
        self.eq
            .iter()
            .all(|r| (value(r) - r.rhs).abs() <= tol * scale(r))
            && self.le.iter().all(|r| value(r) - r.rhs <= tol * scale(r))
    }

    /// Substitutes `x = offset + δ` (offset zero past its length): every row's
    /// right-hand side becomes `rhs − Σ a·offset`, so the program is in δ.
    /// Centring the variables keeps the interior-point iterations well scaled.
    pub fn shift(&mut self, offset: &[f64]) {
        let fix = |r: &mut Row| {
            for &(j, a) in &r.terms {
                if let Some(o) = offset.get(j) {
                    r.rhs -= a * o;
                }
            }
        };
        self.eq.iter_mut().for_each(fix);
        self.le.iter_mut().for_each(fix);
        self.soc.iter_mut().flatten().for_each(fix);
    }

    /// Solves with Clarabel.
    pub fn solve(&self, max_iter: u32) -> Result<ConicSolution, String> {
        self.solve_with_tolerance(max_iter, 1e-8)
    }

    /// Solves with gap and feasibility tolerances `tol` (Clarabel's default is 1e-8).
    pub fn solve_with_tolerance(&self, max_iter: u32, tol: f64) -> Result<ConicSolution, String> {
        blas_on_the_calling_thread();
        let n = self.nvars();
        let mut a = Triplets::default();
        let mut cones = Vec::new();
        // `[q]` ⪰ 0 is `q ≥ 0`, and `[a b; b d] ⪰ 0` is `‖(a − d, 2b)‖ ≤ a + d`:
        // the 1 × 1 and 2 × 2 Gram blocks go to the cheaper cones they are.
        let (mut scalar, mut pairs, mut larger) = (Vec::new(), Vec::new(), Vec::new());
        for (dim, vars) in &self.psd {
            match **vars {
                [q] => scalar.push(q),
                [x, y, z] => pairs.push([x, y, z]),
                _ => larger.push((*dim, vars)),
            }
        }
        let var = |v: usize, k: f64| Row::new(vec![(v, -k)], 0.0);
        a.rows(&self.eq);
        if !self.eq.is_empty() {
            cones.push(SupportedConeT::ZeroConeT(self.eq.len()));
        }
        a.rows(&self.le);
        a.rows(&scalar.iter().map(|&q| var(q, 1.0)).collect::<Vec<_>>());
        if self.le.len() + scalar.len() > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(
                self.le.len() + scalar.len(),
            ));
        }
        for rows in &self.soc {
            a.rows(rows);
            cones.push(SupportedConeT::SecondOrderConeT(rows.len()));
        }
        for [x, y, z] in pairs {
            // `y` is √2·b (the scaled triangle).
            a.rows(&[
                Row::new(vec![(x, -1.0), (z, -1.0)], 0.0),
                Row::new(vec![(x, -1.0), (z, 1.0)], 0.0),
                var(y, std::f64::consts::SQRT_2),
            ]);
            cones.push(SupportedConeT::SecondOrderConeT(3));
        }
        for (dim, vars) in larger {
            a.rows(&vars.iter().map(|&v| var(v, 1.0)).collect::<Vec<_>>());
            cones.push(SupportedConeT::PSDTriangleConeT(dim));
        }
        let Triplets { ii, jj, vv, b } = a;
        let m = b.len();
        let a = CscMatrix::new_from_triplets(m, n, ii, jj, vv);
        let p = CscMatrix::zeros((n, n));
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(max_iter)
            .presolve_enable(false)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .build()
            .map_err(|e| format!("solver settings: {e}"))?;
        let mut solver = DefaultSolver::new(&p, &self.q, &a, &b, &cones, settings)
            .map_err(|e| format!("solver setup: {e}"))?;
        solver.solve();
        let sol = &solver.solution;
        Ok(ConicSolution {
            status: sol.status,
            x: sol.x.clone(),
            objective: sol.obj_val,
            iterations: sol.iterations,
        })
    }
}

/// The constraint matrix `A` (as triplets) and right-hand side `b`, row by row.
#[derive(Default)]
struct Triplets {
    ii: Vec<usize>,
    jj: Vec<usize>,
    vv: Vec<f64>,
    b: Vec<f64>,
}

impl Triplets {
    fn rows(&mut self, rows: &[Row]) {
        for r in rows {
            let row = self.b.len();
            for &(j, a) in &r.terms {
                self.ii.push(row);
                self.jj.push(j);
                self.vv.push(a);
            }
            self.b.push(r.rhs);
        }
    }
}

extern "C" {
    /// OpenBLAS's thread count (every OpenBLAS build exports it).
    fn openblas_set_num_threads(num_threads: std::ffi::c_int);
}

/// Clarabel's dense work is on Gram blocks of a few rows, where OpenBLAS's
/// threads only add overhead; spinning on a shared 2-core machine, they
/// slowed later solves of the same process by up to 1.7× (`cargo bench
/// --bench planner`). So BLAS runs on the calling thread, once set for the
/// whole process (campaigns parallelise over plans instead).
fn blas_on_the_calling_thread() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    // SAFETY: a plain setter of OpenBLAS's global thread count, called once.
    ONCE.call_once(|| unsafe { openblas_set_num_threads(1) });
}
