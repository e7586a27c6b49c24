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
        let n = self.nvars();
        let (mut ii, mut jj, mut vv, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut cones = Vec::new();
        let push_row = |r: &Row,
                        ii: &mut Vec<usize>,
                        jj: &mut Vec<usize>,
                        vv: &mut Vec<f64>,
                        b: &mut Vec<f64>| {
            let row = b.len();
            for &(j, a) in &r.terms {
                ii.push(row);
                jj.push(j);
                vv.push(a);
            }
            b.push(r.rhs);
        };
        for r in &self.eq {
            push_row(r, &mut ii, &mut jj, &mut vv, &mut b);
        }
        if !self.eq.is_empty() {
            cones.push(SupportedConeT::ZeroConeT(self.eq.len()));
        }
        for r in &self.le {
            push_row(r, &mut ii, &mut jj, &mut vv, &mut b);
        }
        if !self.le.is_empty() {
            cones.push(SupportedConeT::NonnegativeConeT(self.le.len()));
        }
        for rows in &self.soc {
            for r in rows {
                push_row(r, &mut ii, &mut jj, &mut vv, &mut b);
            }
            cones.push(SupportedConeT::SecondOrderConeT(rows.len()));
        }
        for (dim, vars) in &self.psd {
            for &v in vars {
                push_row(
                    &Row::new(vec![(v, -1.0)], 0.0),
                    &mut ii,
                    &mut jj,
                    &mut vv,
                    &mut b,
                );
            }
            cones.push(SupportedConeT::PSDTriangleConeT(*dim));
        }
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
