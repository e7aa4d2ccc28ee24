//! A [`SemiDiscreteSystem`] seen through diffsol's operator traits, so diffsol's BDF, TR-BDF2,
//! ESDIRK34 and Tsit45 run on it.
//!
//! The Jacobian is a faer sparse matrix with the system's own pattern (or a dense one for small
//! systems); the system fills its values analytically when it can
//! ([`SemiDiscreteSystem::jacobian_values`]), otherwise it is assembled by finite differences
//! (or analytic J·v products) over a column colouring of that pattern (see
//! [`crate::sparsity`]), never by diffsol's O(n²) detection.

use std::cell::{Cell, RefCell};
use std::time::Instant;

use diffsol::{
    ConstantOp, FaerContext, FaerSparseMat, FaerVec, Matrix, NonLinearOp, NonLinearOpJacobian,
    OdeEquations, OdeEquationsRef, Op, UnitCallable, Vector, VectorCommon,
};
use faer::sparse::SymbolicSparseColMat;

use crate::sparsity::SparsityPattern;
use crate::system::SemiDiscreteSystem;

pub(crate) type Mat = FaerSparseMat<f64>;
pub(crate) type Vec64 = FaerVec<f64>;

/// Largest system accepted without a sparsity pattern (dense Jacobian with n² entries).
pub const MAX_DENSE_UNKNOWNS: usize = 3000;

pub(crate) struct JacobianStructure {
    pattern: SparsityPattern,
    /// Columns grouped by colour (CSR-like: `colour_ptr[c]..colour_ptr[c+1]` into `colour_cols`).
    colour_ptr: Vec<usize>,
    colour_cols: Vec<usize>,
    symbolic: SymbolicSparseColMat<usize>,
}

impl JacobianStructure {
    pub(crate) fn new(pattern: SparsityPattern) -> Self {
        let (colour, ncolours) = pattern.column_colouring();
        let mut colour_ptr = vec![0usize; ncolours + 1];
        for &c in &colour {
            colour_ptr[c + 1] += 1;
        }
        for c in 0..ncolours {
            colour_ptr[c + 1] += colour_ptr[c];
        }
        let mut fill = colour_ptr.clone();
        let mut colour_cols = vec![0usize; colour.len()];
        for (j, &c) in colour.iter().enumerate() {
            colour_cols[fill[c]] = j;
            fill[c] += 1;
        }
        let n = pattern.n();
        let symbolic = SymbolicSparseColMat::new_checked(
            n,
            n,
            pattern.col_ptr().to_vec(),
            None,
            pattern.row_idx().to_vec(),
        );
        Self {
            pattern,
            colour_ptr,
            colour_cols,
            symbolic,
        }
    }

    pub(crate) fn colours(&self) -> usize {
        self.colour_ptr.len() - 1
    }
}

/// Work counters shared by the adapter and the driver.
#[derive(Default)]
pub(crate) struct Counters {
    pub rhs: Cell<usize>,
    pub jvp: Cell<usize>,
    pub jacobians: Cell<usize>,
    /// Of the Jacobians, those the system filled analytically.
    pub analytic_jacobians: Cell<usize>,
    /// Wall time spent in F (every evaluation, also those of a coloured assembly).
    pub rhs_seconds: Cell<f64>,
    /// Wall time spent assembling Jacobians without the F evaluations (the analytic fill, or
    /// the colouring's bookkeeping).
    pub jacobian_seconds: Cell<f64>,
    /// Evaluations whose output had a NaN or infinite entry (see [`NONFINITE_STAND_IN`]).
    pub nonfinite_rhs: Cell<usize>,
}

/// What a NaN or ±∞ entry of F(x) is replaced by before diffsol sees it (with the sign of an
/// infinity; NaN becomes +).
///
/// diffsol's explicit Runge–Kutta stages are formed by a product over *all* stage columns, so a
/// NaN left in one column by a rejected attempt (a step far too large, whose stage states
/// overflowed) survives as 0·NaN = NaN into every later attempt: the solver then fails every
/// error test at t = 0 however small the step (seen on Sod with tsit45 at rtol = 1e-4). A large
/// *finite* stand-in makes the error estimate huge instead, so the step is rejected and
/// shrunk as it should be; 1e100 leaves room for the squares of the error norm (≈ 1e200 /
/// tol²) without overflow. An accepted step never contains it: its error would be ≈ 1e100.
pub const NONFINITE_STAND_IN: f64 = 1e100;

struct Scratch {
    seed: Vec<f64>,
    f0: Vec<f64>,
    f1: Vec<f64>,
    x1: Vec<f64>,
}

/// The equations M dy/dt = F(t, y) with M = I that diffsol integrates.
pub(crate) struct DiffsolEquations<'s, S: SemiDiscreteSystem + ?Sized> {
    pub(crate) system: RefCell<&'s mut S>,
    ctx: FaerContext,
    n: usize,
    initial: Vec<f64>,
    pub(crate) structure: RefCell<JacobianStructure>,
    scratch: RefCell<Scratch>,
    pub(crate) counters: Counters,
}

impl<'s, S: SemiDiscreteSystem + ?Sized> DiffsolEquations<'s, S> {
    pub(crate) fn new(system: &'s mut S, initial: &[f64]) -> Result<Self, String> {
        let n = initial.len();
        let structure = JacobianStructure::new(pattern_of(&*system, n)?);
        Ok(Self {
            system: RefCell::new(system),
            ctx: FaerContext::default(),
            n,
            initial: initial.to_vec(),
            structure: RefCell::new(structure),
            scratch: RefCell::new(Scratch {
                seed: vec![0.0; n],
                f0: vec![0.0; n],
                f1: vec![0.0; n],
                x1: vec![0.0; n],
            }),
            counters: Counters::default(),
        })
    }

    /// Re-read the system's sparsity pattern (after it reported a change).
    pub(crate) fn refresh_pattern(&self) -> Result<(), String> {
        let pattern = pattern_of(&**self.system.borrow(), self.n)?;
        *self.structure.borrow_mut() = JacobianStructure::new(pattern);
        Ok(())
    }

    pub(crate) fn eval_rhs(&self, t: f64, x: &[f64], y: &mut [f64]) {
        self.counters.rhs.set(self.counters.rhs.get() + 1);
        let start = Instant::now();
        self.system.borrow_mut().rhs(t, x, y);
        add_seconds(&self.counters.rhs_seconds, start);
        let mut replaced = false;
        for v in y.iter_mut().filter(|v| !v.is_finite()) {
            *v = if *v == f64::NEG_INFINITY {
                -NONFINITE_STAND_IN
            } else {
                NONFINITE_STAND_IN
            };
            replaced = true;
        }
        if replaced {
            self.counters
                .nonfinite_rhs
                .set(self.counters.nonfinite_rhs.get() + 1);
        }
    }

    /// `jv = J v`, analytic when the system has it, else the forward difference documented on
    /// [`SemiDiscreteSystem::jacobian_vector_product`]. `fx = F(x)` must be supplied for the
    /// difference (it is computed once per Jacobian assembly, not per product).
    fn jvp_with(&self, t: f64, x: &[f64], fx: &[f64], v: &[f64], jv: &mut [f64], x1: &mut [f64]) {
        self.counters.jvp.set(self.counters.jvp.get() + 1);
        if self
            .system
            .borrow_mut()
            .jacobian_vector_product(t, x, v, jv)
        {
            return;
        }
        let vnorm = v.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        if vnorm == 0.0 {
            jv.fill(0.0);
            return;
        }
        let xnorm = x.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        let eps = f64::EPSILON.sqrt() * (1.0 + xnorm) / vnorm;
        for ((xi1, xi), vi) in x1.iter_mut().zip(x).zip(v) {
            *xi1 = xi + eps * vi;
        }
        self.eval_rhs(t, x1, jv);
        for (j, f) in jv.iter_mut().zip(fx) {
            *j = (*j - f) / eps;
        }
    }
}

fn add_seconds(total: &Cell<f64>, since: Instant) {
    total.set(total.get() + since.elapsed().as_secs_f64());
}

fn pattern_of<S: SemiDiscreteSystem + ?Sized>(
    system: &S,
    n: usize,
) -> Result<SparsityPattern, String> {
    match system.sparsity() {
        Some(p) if p.n() == n => Ok(p),
        Some(p) => Err(format!("the system's sparsity pattern is {}×{} but the state has {n} unknowns", p.n(), p.n())),
        None if n <= MAX_DENSE_UNKNOWNS => Ok(SparsityPattern::dense(n)),
        None => Err(format!(
            "implicit integrators need a sparsity pattern for {n} unknowns (a dense Jacobian is accepted up to {MAX_DENSE_UNKNOWNS}); the system provides none"
        )),
    }
}

fn slice(v: &Vec64) -> &[f64] {
    v.inner().col_as_slice(0)
}
fn slice_mut(v: &mut Vec64) -> &mut [f64] {
    v.inner_mut().col_as_slice_mut(0)
}

macro_rules! op_types {
    () => {
        type T = f64;
        type V = Vec64;
        type M = Mat;
        type C = FaerContext;
    };
}

impl<S: SemiDiscreteSystem + ?Sized> Op for DiffsolEquations<'_, S> {
    op_types!();
    fn context(&self) -> &FaerContext {
        &self.ctx
    }
    fn nstates(&self) -> usize {
        self.n
    }
    fn nout(&self) -> usize {
        self.n
    }
    fn nparams(&self) -> usize {
        0
    }
}

pub(crate) struct RhsOp<'a, 's, S: SemiDiscreteSystem + ?Sized> {
    eqn: &'a DiffsolEquations<'s, S>,
}
pub(crate) struct InitOp<'a, 's, S: SemiDiscreteSystem + ?Sized> {
    eqn: &'a DiffsolEquations<'s, S>,
}

macro_rules! delegate_op {
    ($ty:ident) => {
        impl<S: SemiDiscreteSystem + ?Sized> Op for $ty<'_, '_, S> {
            op_types!();
            fn context(&self) -> &FaerContext {
                &self.eqn.ctx
            }
            fn nstates(&self) -> usize {
                self.eqn.n
            }
            fn nout(&self) -> usize {
                self.eqn.n
            }
            fn nparams(&self) -> usize {
                0
            }
        }
    };
}
delegate_op!(RhsOp);
delegate_op!(InitOp);

impl<S: SemiDiscreteSystem + ?Sized> NonLinearOp for RhsOp<'_, '_, S> {
    fn call_inplace(&self, x: &Vec64, t: f64, y: &mut Vec64) {
        self.eqn.eval_rhs(t, slice(x), slice_mut(y));
    }
}

impl<S: SemiDiscreteSystem + ?Sized> NonLinearOpJacobian for RhsOp<'_, '_, S> {
    fn jac_mul_inplace(&self, x: &Vec64, t: f64, v: &Vec64, y: &mut Vec64) {
        let mut scratch = self.eqn.scratch.borrow_mut();
        let Scratch { f0, x1, .. } = &mut *scratch;
        self.eqn.eval_rhs(t, slice(x), f0);
        self.eqn
            .jvp_with(t, slice(x), f0, slice(v), slice_mut(y), x1);
    }

    fn jacobian_sparsity(&self) -> Option<SymbolicSparseColMat<usize>> {
        Some(self.eqn.structure.borrow().symbolic.clone())
    }

    /// The system's analytic Jacobian ([`SemiDiscreteSystem::jacobian_values`]) when it has
    /// one, else the coloured assembly: for each colour c, one product J·(Σ_{j∈c} e_j) yields
    /// every column of that colour, because no two of them share a row. The system's couplings
    /// outside its pattern are frozen meanwhile
    /// (`SemiDiscreteSystem::freeze_couplings_outside_pattern`).
    fn jacobian_inplace(&self, x: &Vec64, t: f64, y: &mut Mat) {
        let eqn = self.eqn;
        let start = Instant::now();
        eqn.counters.jacobians.set(eqn.counters.jacobians.get() + 1);
        let structure = eqn.structure.borrow();
        let x = slice(x);
        let values = y.inner_mut()[0].val_mut();
        let pattern = &structure.pattern;
        if eqn
            .system
            .borrow_mut()
            .jacobian_values(t, x, pattern, values)
        {
            eqn.counters
                .analytic_jacobians
                .set(eqn.counters.analytic_jacobians.get() + 1);
            add_seconds(&eqn.counters.jacobian_seconds, start);
            return;
        }
        let rhs_seconds_before = eqn.counters.rhs_seconds.get();
        let mut scratch = eqn.scratch.borrow_mut();
        let Scratch { seed, f0, f1, x1 } = &mut *scratch;
        eqn.eval_rhs(t, x, f0);
        eqn.system
            .borrow_mut()
            .freeze_couplings_outside_pattern(true);
        for c in 0..structure.colours() {
            let cols = &structure.colour_cols[structure.colour_ptr[c]..structure.colour_ptr[c + 1]];
            for &j in cols {
                seed[j] = 1.0;
            }
            eqn.jvp_with(t, x, f0, seed, f1, x1);
            for &j in cols {
                seed[j] = 0.0;
                for k in pattern.col_ptr()[j]..pattern.col_ptr()[j + 1] {
                    values[k] = f1[pattern.row_idx()[k]];
                }
            }
        }
        eqn.system
            .borrow_mut()
            .freeze_couplings_outside_pattern(false);
        let in_rhs = eqn.counters.rhs_seconds.get() - rhs_seconds_before;
        add_seconds(&eqn.counters.jacobian_seconds, start);
        eqn.counters
            .jacobian_seconds
            .set(eqn.counters.jacobian_seconds.get() - in_rhs);
    }
}

impl<S: SemiDiscreteSystem + ?Sized> ConstantOp for InitOp<'_, '_, S> {
    fn call_inplace(&self, _t: f64, y: &mut Vec64) {
        slice_mut(y).copy_from_slice(&self.eqn.initial);
    }
}

impl<'a, 's, S: SemiDiscreteSystem + ?Sized> OdeEquationsRef<'a> for DiffsolEquations<'s, S> {
    type Mass = UnitCallable<Mat>;
    type Rhs = RhsOp<'a, 's, S>;
    type Root = UnitCallable<Mat>;
    type Init = InitOp<'a, 's, S>;
    type Out = UnitCallable<Mat>;
    type Reset = UnitCallable<Mat>;
}

impl<'s, S: SemiDiscreteSystem + ?Sized> OdeEquations for DiffsolEquations<'s, S> {
    fn rhs(&self) -> RhsOp<'_, 's, S> {
        RhsOp { eqn: self }
    }
    fn mass(&self) -> Option<UnitCallable<Mat>> {
        None
    }
    fn init(&self) -> InitOp<'_, 's, S> {
        InitOp { eqn: self }
    }
    fn set_params(&mut self, _p: &Vec64) {}
    fn get_params(&self, _p: &mut Vec64) {}
}

pub(crate) fn as_slice(v: &Vec64) -> &[f64] {
    slice(v)
}
pub(crate) fn as_mut_slice(v: &mut Vec64) -> &mut [f64] {
    slice_mut(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use diffsol::MatrixCommon;

    /// F_i = −a x_i − b x̄ with x̄ the mean of x: a global coupling of size b/n per entry that
    /// the diagonal pattern omits. `honours_freeze`: whether the system implements the hook.
    struct MeanCoupled {
        a: f64,
        b: f64,
        honours_freeze: bool,
        last_mean: f64,
        frozen_mean: Option<f64>,
    }

    const N: usize = 6;

    impl SemiDiscreteSystem for MeanCoupled {
        fn len(&self) -> usize {
            N
        }
        fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
            let mean = self
                .frozen_mean
                .unwrap_or_else(|| x.iter().sum::<f64>() / N as f64);
            self.last_mean = mean;
            for (d, xi) in dxdt.iter_mut().zip(x) {
                *d = -self.a * xi - self.b * mean;
            }
        }
        fn sparsity(&self) -> Option<SparsityPattern> {
            SparsityPattern::from_entries(N, (0..N).map(|i| (i, i))).ok()
        }
        fn freeze_couplings_outside_pattern(&mut self, frozen: bool) {
            if self.honours_freeze {
                self.frozen_mean = frozen.then_some(self.last_mean);
            }
        }
    }

    /// The diagonal pattern has one colour, so the assembly perturbs all columns at once: with
    /// the mean frozen each diagonal entry is the local −a, otherwise every column's b/n lands
    /// on every diagonal (−a − b instead of the true −a − b/n).
    #[test]
    fn frozen_couplings_keep_the_coloured_entries_local() {
        let (a, b) = (2.0, 30.0);
        for (honours_freeze, expected) in [(true, -a), (false, -a - b)] {
            let mut system = MeanCoupled {
                a,
                b,
                honours_freeze,
                last_mean: 0.0,
                frozen_mean: None,
            };
            let x0: Vec<f64> = (0..N).map(|i| 1.0 + i as f64).collect();
            let eqn = DiffsolEquations::new(&mut system, &x0).unwrap();
            assert_eq!(eqn.structure.borrow().colours(), 1);
            let x = Vec64::from_vec(x0.clone(), eqn.ctx);
            let jacobian = eqn.rhs().jacobian(&x, 0.0);
            for &value in jacobian.inner()[0].val() {
                assert!(
                    (value - expected).abs() < 1e-6 * expected.abs(),
                    "honours_freeze = {honours_freeze}: {value}, expected {expected}"
                );
            }
            assert_eq!(system.frozen_mean, None, "the assembly must unfreeze");
        }
    }

    /// F_i = −k_i x_i + c (x_{i−1} − 2 x_i + x_{i+1}) + x_i² (periodic): J is tridiagonal
    /// (plus the corners) with J_ii = −k_i − 2c + 2x_i, J_{i,i±1} = c, known in closed form.
    /// `analytic`: whether the system fills J itself.
    struct Chain {
        k: Vec<f64>,
        c: f64,
        analytic: bool,
    }

    impl SemiDiscreteSystem for Chain {
        fn len(&self) -> usize {
            self.k.len()
        }
        fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
            let n = x.len();
            for i in 0..n {
                let (left, right) = (x[(i + n - 1) % n], x[(i + 1) % n]);
                dxdt[i] = -self.k[i] * x[i] + self.c * (left - 2.0 * x[i] + right) + x[i] * x[i];
            }
        }
        fn sparsity(&self) -> Option<SparsityPattern> {
            let n = self.k.len();
            SparsityPattern::from_entries(
                n,
                (0..n).flat_map(|i| [(i, (i + n - 1) % n), (i, (i + 1) % n)]),
            )
            .ok()
        }
        fn jacobian_values(
            &mut self,
            _t: f64,
            x: &[f64],
            pattern: &SparsityPattern,
            values: &mut [f64],
        ) -> bool {
            if !self.analytic {
                return false;
            }
            for col in 0..pattern.n() {
                let entries = pattern.col_ptr()[col]..pattern.col_ptr()[col + 1];
                for (value, &row) in values[entries.clone()]
                    .iter_mut()
                    .zip(&pattern.row_idx()[entries])
                {
                    *value = if row == col {
                        -self.k[row] - 2.0 * self.c + 2.0 * x[row]
                    } else {
                        self.c
                    };
                }
            }
            true
        }
    }

    /// The adapter takes the system's values when it offers them (no evaluation of F, exact
    /// entries) and otherwise the coloured differences, which agree to their truncation error.
    #[test]
    fn analytic_jacobian_values_replace_the_coloured_assembly() {
        let n = 9;
        let x0: Vec<f64> = (0..n).map(|i| 0.1 + 0.05 * i as f64).collect();
        let mut matrices = Vec::new();
        for analytic in [true, false] {
            let mut system = Chain {
                k: (0..n).map(|i| 1.0 + i as f64).collect(),
                c: 3.0,
                analytic,
            };
            let eqn = DiffsolEquations::new(&mut system, &x0).unwrap();
            let x = Vec64::from_vec(x0.clone(), eqn.ctx);
            let jacobian = eqn.rhs().jacobian(&x, 0.0);
            assert_eq!(eqn.counters.jacobians.get(), 1);
            assert_eq!(eqn.counters.analytic_jacobians.get(), analytic as usize);
            // The analytic path evaluates F not at all; the coloured one once per colour + 1.
            let colours = eqn.structure.borrow().colours();
            let expected_rhs = if analytic { 0 } else { colours + 1 };
            assert_eq!(eqn.counters.rhs.get(), expected_rhs);
            matrices.push(jacobian.inner()[0].val().to_vec());
        }
        let pattern = SparsityPattern::from_entries(
            n,
            (0..n).flat_map(|i| [(i, (i + n - 1) % n), (i, (i + 1) % n)]),
        )
        .unwrap();
        for col in 0..n {
            let entries = pattern.col_ptr()[col]..pattern.col_ptr()[col + 1];
            let analytic = &matrices[0][entries.clone()];
            let coloured = &matrices[1][entries.clone()];
            for ((&row, &analytic), &coloured) in pattern.row_idx()[entries]
                .iter()
                .zip(analytic)
                .zip(coloured)
            {
                let exact = if row == col {
                    -(1.0 + row as f64) - 6.0 + 2.0 * x0[row]
                } else {
                    3.0
                };
                assert_eq!(analytic, exact, "analytic entry ({row}, {col})");
                assert!(
                    (coloured - exact).abs() < 1e-6,
                    "coloured entry ({row}, {col}): {coloured} vs {exact}"
                );
            }
        }
    }
}
