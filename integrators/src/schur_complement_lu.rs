//! A sparse LU for diffsol's Newton matrices that first eliminates the *kinematic* unknowns:
//! those whose row holds only its diagonal and one other entry, as the rows of a second-order
//! system written in first order (dx/dt = v: the Newton matrix I − hγJ has the row
//! e_x − hγ e_v there).
//!
//! With the unknowns split into the eliminated set E and the rest R, and every row of E
//! holding its diagonal and one column k(i) ∈ R,
//!
//! ```text
//!     M = [ A  B ]   A = diag(M_ii) (i ∈ E),   B: one entry M_{i,k(i)} per row,
//!         [ C  D ]
//!
//!     S = D − C A⁻¹ B,   S[:, k] = D[:, k] − Σ_{i: k(i) = k} (M_{i,k}/M_ii) C[:, i]
//! ```
//!
//! is the Schur complement on R; M x = b is solved as S x_R = b_R − C A⁻¹ b_E, then
//! x_i = (b_i − M_{i,k(i)} x_{k(i)})/M_ii. S has the pattern of D with the columns of C folded
//! onto their partners, so on a particle system it is the neighbour pattern over the remaining
//! fields. What it buys: faer's LU (partial pivoting, columns ordered by COLAMD for AᵀA) costs
//! about the cube of the unknowns per particle in its dense fronts. On a periodic 50 × 50
//! lattice with a 13-point stencil one numeric factorisation took 1.26 s with 5 unknowns per
//! point and 0.39 s with 3 (the SPH state in 2D: position, velocity, ρ; with the positions
//! eliminated, velocity and ρ), one thread, faer 0.24.
//!
//! The pivots M_ii are taken as they come, without pivoting: on the Newton matrix of
//! dx/dt = v they are exactly 1 (J_xx = 0). A zero or non-finite one makes the next solve fail
//! with an error that names the row, never a panic. A row whose partner is itself kinematic
//! (a chain) is kept in R, so A stays diagonal; with no kinematic rows S = M and this is the
//! plain sparse LU.

use std::cell::RefCell;

use diffsol::{
    FaerContext, FaerSparseMat, FaerVec, LaError, LaLinearOp, Matrix, MatrixCommon, Vector,
};
use diffsol_la::LinearSolver;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::reborrow::Reborrow;
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};

type Mat = FaerSparseMat<f64>;
type Vec64 = FaerVec<f64>;

/// One eliminated row i with its partner column k(i).
#[derive(Clone, Copy, Debug)]
struct Eliminated {
    row: usize,
    /// k(i) as an index of R.
    partner: usize,
    /// Positions of M_ii and M_{i,k(i)} in M's value array.
    diagonal: usize,
    off_diagonal: usize,
}

/// An entry of C[:, i]: its position in M's values, its row in R and its slot in S's values.
#[derive(Clone, Copy, Debug)]
struct Coupling {
    source: usize,
    row: usize,
    target: usize,
}

struct Factorisation {
    m: Mat,
    eliminated: Vec<Eliminated>,
    /// `couplings[coupling_ptr[e]..coupling_ptr[e + 1]]`: the column C[:, i] of eliminated e.
    coupling_ptr: Vec<usize>,
    couplings: Vec<Coupling>,
    /// The entries of D: (position in M's values, slot in S's values).
    direct: Vec<(usize, usize)>,
    /// The global index of each unknown of R.
    kept: Vec<usize>,
    /// 1/M_ii and M_{i,k(i)}/M_ii of each eliminated row, from the last linearisation.
    inverse_diagonal: Vec<f64>,
    factor: Vec<f64>,
    s: SparseColMat<usize, f64>,
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    factor_scratch: MemBuffer,
    solve_scratch: RefCell<MemBuffer>,
    reduced: RefCell<Vec<f64>>,
    /// Why the last linearisation cannot be solved with (a zero pivot, a failed LU).
    failure: Option<String>,
}

/// Sparse LU after the elimination of the kinematic unknowns (see the module documentation);
/// a drop-in for diffsol's `FaerSparseLU` on `FaerSparseMat<f64>`.
#[derive(Default)]
pub struct SchurComplementLu {
    factorisation: Option<Factorisation>,
    /// Why the last `set_sparsity` left no factorisation.
    setup_failure: Option<String>,
}

impl SchurComplementLu {
    /// The number of unknowns eliminated before the LU (0 before `set_sparsity`).
    pub fn eliminated(&self) -> usize {
        self.factorisation
            .as_ref()
            .map_or(0, |f| f.eliminated.len())
    }
}

impl Factorisation {
    fn new(m: Mat) -> Result<Self, String> {
        let pattern = m.inner()[0].symbolic();
        let n = pattern.nrows();
        let (col_ptr, row_idx) = (pattern.col_ptr(), pattern.row_idx());
        // Rows holding their diagonal and exactly one other entry.
        let mut row_entries = vec![0usize; n];
        let mut has_diagonal = vec![false; n];
        let mut other = vec![usize::MAX; n];
        for col in 0..n {
            for &row in &row_idx[col_ptr[col]..col_ptr[col + 1]] {
                row_entries[row] += 1;
                if row == col {
                    has_diagonal[row] = true;
                } else {
                    other[row] = col;
                }
            }
        }
        let candidate = |i: usize| row_entries[i] == 2 && has_diagonal[i];
        let is_eliminated: Vec<bool> = (0..n)
            .map(|i| candidate(i) && !candidate(other[i]))
            .collect();
        let kept: Vec<usize> = (0..n).filter(|&i| !is_eliminated[i]).collect();
        let mut reduced_of = vec![usize::MAX; n];
        for (r, &g) in kept.iter().enumerate() {
            reduced_of[g] = r;
        }
        let position = |row: usize, col: usize| -> usize {
            let entries = &row_idx[col_ptr[col]..col_ptr[col + 1]];
            col_ptr[col]
                + entries
                    .iter()
                    .position(|&r| r == row)
                    .expect("an entry counted above")
        };
        let eliminated: Vec<Eliminated> = (0..n)
            .filter(|&i| is_eliminated[i])
            .map(|i| Eliminated {
                row: i,
                partner: reduced_of[other[i]],
                diagonal: position(i, i),
                off_diagonal: position(i, other[i]),
            })
            .collect();
        // The eliminated rows folded onto each column of R.
        let nr = kept.len();
        let mut folded_ptr = vec![0usize; nr + 1];
        for e in &eliminated {
            folded_ptr[e.partner + 1] += 1;
        }
        for r in 0..nr {
            folded_ptr[r + 1] += folded_ptr[r];
        }
        let mut folded = vec![0usize; eliminated.len()];
        let mut fill = folded_ptr.clone();
        for (index, e) in eliminated.iter().enumerate() {
            folded[fill[e.partner]] = index;
            fill[e.partner] += 1;
        }
        // The pattern of S, column by column, and where each entry of D and C lands in it.
        let mut s_col_ptr = Vec::with_capacity(nr + 1);
        s_col_ptr.push(0usize);
        let mut s_row_idx: Vec<usize> = Vec::new();
        let mut slot = vec![usize::MAX; nr];
        let mut column_rows: Vec<usize> = Vec::new();
        let mut direct = Vec::new();
        let mut coupling_of: Vec<Vec<Coupling>> = vec![Vec::new(); eliminated.len()];
        for (r, &k) in kept.iter().enumerate() {
            column_rows.clear();
            let sources = std::iter::once(k).chain(
                folded[folded_ptr[r]..folded_ptr[r + 1]]
                    .iter()
                    .map(|&e| eliminated[e].row),
            );
            for col in sources {
                for &row in &row_idx[col_ptr[col]..col_ptr[col + 1]] {
                    let rr = reduced_of[row];
                    if rr != usize::MAX && slot[rr] == usize::MAX {
                        slot[rr] = 0;
                        column_rows.push(rr);
                    }
                }
            }
            column_rows.sort_unstable();
            let start = s_row_idx.len();
            for (offset, &rr) in column_rows.iter().enumerate() {
                slot[rr] = start + offset;
            }
            s_row_idx.extend_from_slice(&column_rows);
            for entry in col_ptr[k]..col_ptr[k + 1] {
                let rr = reduced_of[row_idx[entry]];
                if rr != usize::MAX {
                    direct.push((entry, slot[rr]));
                }
            }
            for &e in &folded[folded_ptr[r]..folded_ptr[r + 1]] {
                let i = eliminated[e].row;
                for entry in col_ptr[i]..col_ptr[i + 1] {
                    let rr = reduced_of[row_idx[entry]];
                    if rr != usize::MAX {
                        coupling_of[e].push(Coupling {
                            source: entry,
                            row: rr,
                            target: slot[rr],
                        });
                    }
                }
            }
            for &rr in &column_rows {
                slot[rr] = usize::MAX;
            }
            s_col_ptr.push(s_row_idx.len());
        }
        let mut coupling_ptr = Vec::with_capacity(eliminated.len() + 1);
        coupling_ptr.push(0);
        let mut couplings = Vec::new();
        for column in coupling_of {
            couplings.extend_from_slice(&column);
            coupling_ptr.push(couplings.len());
        }
        let nnz = s_row_idx.len();
        let s_pattern = SymbolicSparseColMat::new_checked(nr, nr, s_col_ptr, None, s_row_idx);
        let symbolic = factorize_symbolic_lu(s_pattern.rb(), Default::default())
            .map_err(|e| format!("symbolic LU of the reduced matrix failed: {e:?}"))?;
        let factor_scratch = MemBuffer::new(
            symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
        );
        let solve_scratch = RefCell::new(MemBuffer::new(
            symbolic
                .solve_in_place_scratch::<f64>(1, Par::Seq)
                .or(symbolic.solve_transpose_in_place_scratch::<f64>(1, Par::Seq)),
        ));
        let ne = eliminated.len();
        Ok(Self {
            m,
            eliminated,
            coupling_ptr,
            couplings,
            direct,
            kept,
            inverse_diagonal: vec![0.0; ne],
            factor: vec![0.0; ne],
            s: SparseColMat::new(s_pattern, vec![0.0; nnz]),
            symbolic,
            numeric: NumericLu::new(),
            factor_scratch,
            solve_scratch,
            reduced: RefCell::new(vec![0.0; nr]),
            failure: Some("no linearisation yet".to_string()),
        })
    }

    /// Forms S from the values of M and factorises it.
    fn factorise(&mut self) {
        self.failure = None;
        let m = self.m.inner()[0].val();
        for (e, row) in self.eliminated.iter().enumerate() {
            let pivot = m[row.diagonal];
            if pivot == 0.0 || !pivot.is_finite() {
                self.failure = Some(format!("the pivot of kinematic row {} is {pivot}", row.row));
                return;
            }
            self.inverse_diagonal[e] = 1.0 / pivot;
            self.factor[e] = m[row.off_diagonal] / pivot;
        }
        let s = self.s.val_mut();
        s.fill(0.0);
        for &(source, target) in &self.direct {
            s[target] += m[source];
        }
        for (e, &factor) in self.factor.iter().enumerate() {
            for c in &self.couplings[self.coupling_ptr[e]..self.coupling_ptr[e + 1]] {
                s[c.target] -= factor * m[c.source];
            }
        }
        if let Err(e) = self.symbolic.factorize_numeric_lu(
            &mut self.numeric,
            self.s.rb(),
            Par::Seq,
            MemStack::new(&mut self.factor_scratch),
            Default::default(),
        ) {
            self.failure = Some(format!("the LU of the reduced matrix failed: {e:?}"));
        }
    }

    fn solve(&self, b: &mut [f64], transpose: bool) -> Result<(), LaError> {
        if let Some(failure) = &self.failure {
            return Err(LaError::Other(format!("Schur-complement LU: {failure}")));
        }
        let m = self.m.inner()[0].val();
        let mut y = self.reduced.borrow_mut();
        for (value, &g) in y.iter_mut().zip(&self.kept) {
            *value = b[g];
        }
        for (e, row) in self.eliminated.iter().enumerate() {
            let scaled = b[row.row] * self.inverse_diagonal[e];
            if transpose {
                y[row.partner] -= m[row.off_diagonal] * scaled;
            } else {
                for c in &self.couplings[self.coupling_ptr[e]..self.coupling_ptr[e + 1]] {
                    y[c.row] -= m[c.source] * scaled;
                }
            }
        }
        {
            let lu = LuRef::new_unchecked(&self.symbolic, &self.numeric);
            let mut scratch = self.solve_scratch.borrow_mut();
            let stack = MemStack::new(&mut scratch);
            let rhs = MatMut::from_column_major_slice_mut(&mut y[..], self.kept.len(), 1);
            if transpose {
                lu.solve_transpose_in_place_with_conj(Conj::No, rhs, Par::Seq, stack);
            } else {
                lu.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack);
            }
        }
        for (e, row) in self.eliminated.iter().enumerate() {
            let mut value = b[row.row];
            if transpose {
                for c in &self.couplings[self.coupling_ptr[e]..self.coupling_ptr[e + 1]] {
                    value -= m[c.source] * y[c.row];
                }
            } else {
                value -= m[row.off_diagonal] * y[row.partner];
            }
            b[row.row] = value * self.inverse_diagonal[e];
        }
        for (&value, &g) in y.iter().zip(&self.kept) {
            b[g] = value;
        }
        Ok(())
    }
}

fn single_column(x: &mut Vec64) -> Result<&mut [f64], LaError> {
    let data = x.inner_mut();
    if data.ncols() != 1 {
        return Err(LaError::Other(format!(
            "Schur-complement LU: {} batched right-hand sides, only one is supported",
            data.ncols()
        )));
    }
    Ok(data.col_as_slice_mut(0))
}

impl LinearSolver<Mat> for SchurComplementLu {
    fn set_linearisation<C: LaLinearOp<T = f64, V = Vec64, M = Mat, C = FaerContext>>(
        &mut self,
        op: &C,
    ) {
        if let Some(f) = self.factorisation.as_mut() {
            op.matrix_inplace(&mut f.m);
            f.factorise();
        }
    }

    fn set_sparsity<C: LaLinearOp<T = f64, V = Vec64, M = Mat, C = FaerContext>>(
        &mut self,
        op: &C,
    ) {
        let m = Mat::new_from_sparsity(op.nrows(), op.ncols(), op.sparsity(), *op.context());
        match Factorisation::new(m) {
            Ok(f) => {
                self.factorisation = Some(f);
                self.setup_failure = None;
            }
            Err(why) => {
                self.factorisation = None;
                self.setup_failure = Some(why);
            }
        }
    }

    fn solve_in_place(&self, x: &mut Vec64) -> Result<(), LaError> {
        self.ready()?.solve(single_column(x)?, false)
    }

    fn solve_transpose_in_place(&self, x: &mut Vec64) -> Result<(), LaError> {
        self.ready()?.solve(single_column(x)?, true)
    }
}

impl SchurComplementLu {
    fn ready(&self) -> Result<&Factorisation, LaError> {
        self.factorisation.as_ref().ok_or_else(|| {
            LaError::Other(format!(
                "Schur-complement LU: {}",
                self.setup_failure.as_deref().unwrap_or("no sparsity set")
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use diffsol::FaerSparseLU;
    use faer::sparse::SymbolicSparseColMat;

    /// A fixed matrix seen as diffsol's linear operator.
    struct Fixed {
        m: Mat,
        pattern: SymbolicSparseColMat<usize>,
        entries: Vec<(usize, usize, f64)>,
    }

    impl Fixed {
        fn new(n: usize, entries: Vec<(usize, usize, f64)>) -> Self {
            let indices = entries.iter().map(|&(r, c, _)| (r, c)).collect();
            let values = entries.iter().map(|&(_, _, v)| v).collect();
            let m = Mat::try_from_triplets(n, n, indices, values, FaerContext::default())
                .expect("distinct entries");
            let symbolic = m.inner()[0].symbolic();
            let pattern = SymbolicSparseColMat::new_checked(
                n,
                n,
                symbolic.col_ptr().to_vec(),
                None,
                symbolic.row_idx().to_vec(),
            );
            Self {
                m,
                pattern,
                entries,
            }
        }

        /// ‖M x − b‖∞ / ‖b‖∞ (or with Mᵀ).
        fn residual(&self, x: &[f64], b: &[f64], transpose: bool) -> f64 {
            let mut r = b.iter().map(|v| -v).collect::<Vec<_>>();
            for &(i, j, v) in &self.entries {
                let (i, j) = if transpose { (j, i) } else { (i, j) };
                r[i] += v * x[j];
            }
            let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, a| m.max(a.abs()));
            norm(&r) / norm(b)
        }
    }

    impl LaLinearOp for Fixed {
        type T = f64;
        type V = Vec64;
        type M = Mat;
        type C = FaerContext;
        fn nrows(&self) -> usize {
            self.m.nrows()
        }
        fn ncols(&self) -> usize {
            self.m.ncols()
        }
        fn context(&self) -> &FaerContext {
            self.m.context()
        }
        fn matrix_inplace(&self, y: &mut Mat) {
            y.inner_mut()[0]
                .val_mut()
                .copy_from_slice(self.m.inner()[0].val());
        }
        fn sparsity(&self) -> Option<SymbolicSparseColMat<usize>> {
            Some(self.pattern.clone())
        }
    }

    fn pseudo_random(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// The Newton matrix of a periodic chain of `n` points with a position, a velocity and a
    /// density each (unknowns x: 0..n, v: n..2n, ρ: 2n..3n): the rows of x are
    /// d_i e_x − c e_v (d_i ≠ 1 so that the pivot is exercised), the rows of v and ρ couple
    /// every field of the point and its two neighbours.
    fn chain(n: usize, c: f64) -> Fixed {
        let mut seed = 7;
        let mut entries = Vec::new();
        for i in 0..n {
            entries.push((i, i, 1.0 + 0.1 * i as f64));
            entries.push((i, n + i, -c));
        }
        for field in 1..3 {
            for i in 0..n {
                let row = field * n + i;
                for j in [(i + n - 1) % n, i, (i + 1) % n] {
                    for column_field in 0..3 {
                        let col = column_field * n + j;
                        let value = if row == col {
                            4.0
                        } else {
                            c * pseudo_random(&mut seed)
                        };
                        entries.push((row, col, value));
                    }
                }
            }
        }
        Fixed::new(3 * n, entries)
    }

    fn right_hand_side(n: usize) -> Vec<f64> {
        let mut seed = 11;
        (0..n).map(|_| pseudo_random(&mut seed)).collect()
    }

    fn solve(op: &Fixed, b: &[f64], transpose: bool) -> Result<Vec<f64>, LaError> {
        let mut lu = SchurComplementLu::default();
        lu.set_sparsity(op);
        lu.set_linearisation(op);
        let mut x = Vec64::from_vec(b.to_vec(), FaerContext::default());
        if transpose {
            lu.solve_transpose_in_place(&mut x)?;
        } else {
            lu.solve_in_place(&mut x)?;
        }
        Ok(crate::diffsol_adapter::as_slice(&x).to_vec())
    }

    #[test]
    fn the_positions_are_eliminated_and_both_solves_agree_with_the_plain_lu() {
        let n = 12;
        let op = chain(n, 3.0);
        let b = right_hand_side(3 * n);
        let mut lu = SchurComplementLu::default();
        lu.set_sparsity(&op);
        assert_eq!(lu.eliminated(), n);
        for transpose in [false, true] {
            let x = solve(&op, &b, transpose).unwrap();
            assert!(
                op.residual(&x, &b, transpose) < 1e-13,
                "transpose = {transpose}"
            );
            let mut plain = FaerSparseLU::<f64>::default();
            plain.set_sparsity(&op);
            plain.set_linearisation(&op);
            let mut y = Vec64::from_vec(b.clone(), FaerContext::default());
            if transpose {
                plain.solve_transpose_in_place(&mut y).unwrap();
            } else {
                plain.solve_in_place(&mut y).unwrap();
            }
            let y = crate::diffsol_adapter::as_slice(&y);
            let difference = x
                .iter()
                .zip(y)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let size = y.iter().fold(0.0f64, |m, a| m.max(a.abs()));
            assert!(difference < 1e-12 * size, "transpose = {transpose}");
        }
    }

    #[test]
    fn a_kinematic_row_whose_partner_is_kinematic_is_kept() {
        // Row 0 = {0, 1}, row 1 = {1, 2}, row 2 couples all: only row 1 goes.
        let op = Fixed::new(
            3,
            vec![
                (0, 0, 1.0),
                (0, 1, -2.0),
                (1, 1, 1.0),
                (1, 2, -3.0),
                (2, 0, 0.5),
                (2, 1, 0.25),
                (2, 2, 2.0),
            ],
        );
        let mut lu = SchurComplementLu::default();
        lu.set_sparsity(&op);
        assert_eq!(lu.eliminated(), 1);
        let b = [1.0, -1.0, 0.5];
        for transpose in [false, true] {
            let x = solve(&op, &b, transpose).unwrap();
            assert!(
                op.residual(&x, &b, transpose) < 1e-15,
                "transpose = {transpose}"
            );
        }
    }

    #[test]
    fn without_kinematic_rows_it_is_the_plain_lu() {
        let op = Fixed::new(2, vec![(0, 0, 2.0), (0, 1, 1.0), (1, 0, 1.0), (1, 1, 3.0)]);
        let mut lu = SchurComplementLu::default();
        lu.set_sparsity(&op);
        assert_eq!(lu.eliminated(), 0);
        let x = solve(&op, &[3.0, 4.0], false).unwrap();
        assert!(op.residual(&x, &[3.0, 4.0], false) < 1e-15);
    }

    #[test]
    fn a_zero_kinematic_pivot_is_an_error_that_names_the_row() {
        let n = 4;
        let mut op = chain(n, 1.0);
        let diagonal = op.entries.iter().position(|&(r, c, _)| r == 2 && c == 2);
        op.entries[diagonal.unwrap()].2 = 0.0;
        let op = Fixed::new(3 * n, op.entries);
        let error = solve(&op, &right_hand_side(3 * n), false).unwrap_err();
        assert!(
            error.to_string().contains("pivot of kinematic row 2 is 0"),
            "{error}"
        );
    }

    #[test]
    fn a_solve_before_any_sparsity_is_an_error() {
        let lu = SchurComplementLu::default();
        let mut x = Vec64::from_vec(vec![1.0], FaerContext::default());
        let error = lu.solve_in_place(&mut x).unwrap_err();
        assert!(error.to_string().contains("no sparsity set"), "{error}");
    }
}
