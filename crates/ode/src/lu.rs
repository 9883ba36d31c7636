//! Partially pivoted LU decomposition on the leading `n x n` block of a stack [`Matrix`].
//!
//! The integrator factors its iteration matrix once per step attempt and solves six times
//! with it, so both routines work in place, loop over `n` only (never over [`N_MAX`]) and
//! allocate nothing. Doolittle form: after [`lu_factor`], the strict lower triangle holds the
//! multipliers of L (unit diagonal implied) and the upper triangle holds U; `piv[k]` is the
//! row swapped with row `k` at elimination step `k`.
//!
//! The integrator itself uses [`factor`] and [`solve`], the same elimination on a matrix of
//! exactly `N x N` (its state count, a compile-time size): the same pivots in the same
//! order and the same operations, so the same bits, without the loops over a run-time `n`
//! inside an [`N_MAX`] square.
use crate::system::{Matrix, Vector, N_MAX};

/// The matrix is singular to working precision (a zero or non-finite pivot).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LuError;

impl std::fmt::Display for LuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "matrix is singular to working precision")
    }
}

impl std::error::Error for LuError {}

/// Factors the leading n x n block of `a` in place (L below the diagonal, U on and above),
/// recording the row permutation in `piv`.
///
/// Fails with [`LuError`] when a pivot is exactly zero or not finite, or when `n > N_MAX`.
/// A pivot that is tiny but non-zero is accepted: the caller's error control decides whether
/// the resulting step is usable.
pub fn lu_factor(a: &mut Matrix, n: usize, piv: &mut [usize; N_MAX]) -> Result<(), LuError> {
    if n > N_MAX {
        return Err(LuError);
    }
    factor_rows(&mut a[..n], n, &mut piv[..n])
}

/// Solves A x = b for the factored A, overwriting b (leading n entries).
pub fn lu_solve(a: &Matrix, n: usize, piv: &[usize; N_MAX], b: &mut Vector) {
    let n = n.min(N_MAX);
    solve_rows(&a[..n], n, &piv[..n], &mut b[..n]);
}

/// [`lu_factor`] on an `N x N` matrix (all of it).
pub(crate) fn factor<const N: usize>(
    a: &mut [[f64; N]; N],
    piv: &mut [usize; N],
) -> Result<(), LuError> {
    factor_rows(a, N, piv)
}

/// [`lu_solve`] for a matrix factored by [`factor`].
pub(crate) fn solve<const N: usize>(a: &[[f64; N]; N], piv: &[usize; N], b: &mut [f64; N]) {
    solve_rows(a, N, piv, b)
}

/// The elimination of both forms: `a` holds exactly the `n` rows to factor, each of width
/// `W >= n` (only the first `n` columns are read). Inlined into each caller, so [`factor`]
/// runs it with its compile-time `N` as the bound of every loop.
#[inline(always)]
fn factor_rows<const W: usize>(
    a: &mut [[f64; W]],
    n: usize,
    piv: &mut [usize],
) -> Result<(), LuError> {
    for k in 0..n {
        // Pivot: the largest magnitude in column k at or below the diagonal.
        let mut p = k;
        let mut big = a[k][k].abs();
        for i in (k + 1)..n {
            let v = a[i][k].abs();
            if v > big {
                big = v;
                p = i;
            }
        }
        if big == 0.0 || !big.is_finite() {
            return Err(LuError);
        }
        piv[k] = p;
        if p != k {
            a.swap(p, k);
        }
        let inv = 1.0 / a[k][k];
        let (top, bottom) = a.split_at_mut(k + 1);
        let row_k = &top[k];
        for row_i in bottom.iter_mut() {
            let m = row_i[k] * inv;
            row_i[k] = m;
            if m != 0.0 {
                for j in (k + 1)..n {
                    row_i[j] -= m * row_k[j];
                }
            }
        }
    }
    Ok(())
}

/// The substitutions of both forms, for `a` and `piv` from [`factor_rows`] and `b` of
/// length `n`.
#[inline(always)]
fn solve_rows<const W: usize>(a: &[[f64; W]], n: usize, piv: &[usize], b: &mut [f64]) {
    // Whole rows were swapped during the factorization (multipliers included), so P A = L U
    // with the final L: apply every interchange to b first, then substitute forward.
    for k in 0..n {
        let p = piv[k];
        if p != k {
            b.swap(p, k);
        }
    }
    for k in 0..n {
        let bk = b[k];
        if bk != 0.0 {
            for i in (k + 1)..n {
                b[i] -= a[i][k] * bk;
            }
        }
    }
    // Back substitution with U.
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in (k + 1)..n {
            s -= a[k][j] * b[j];
        }
        b[k] = s / a[k][k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(rows: &[&[f64]]) -> Matrix {
        let mut m = [[0.0; N_MAX]; N_MAX];
        for (i, r) in rows.iter().enumerate() {
            m[i][..r.len()].copy_from_slice(r);
        }
        m
    }

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        // a[0][0] = 0 forces a row swap.
        let a0 = mat(&[&[0.0, 2.0, 1.0], &[1.0, 1.0, 1.0], &[4.0, -1.0, 3.0]]);
        let x_true = [1.0, -2.0, 3.0];
        let mut b = [0.0; N_MAX];
        for i in 0..3 {
            b[i] = (0..3).map(|j| a0[i][j] * x_true[j]).sum();
        }
        let mut a = a0;
        let mut piv = [0; N_MAX];
        lu_factor(&mut a, 3, &mut piv).unwrap();
        lu_solve(&a, 3, &piv, &mut b);
        for i in 0..3 {
            assert!((b[i] - x_true[i]).abs() < 1e-14, "x[{i}] = {}", b[i]);
        }
        // Entries past n are untouched.
        assert!(b[3..].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn solves_a_dense_system_with_many_interchanges() {
        // A deterministic pseudo-random 9 x 9 matrix; check the residual of the solve.
        let n = 9;
        let mut a0 = [[0.0; N_MAX]; N_MAX];
        let mut g = test_support::rng::Lcg(12345);
        for row in a0.iter_mut().take(n) {
            for v in row.iter_mut().take(n) {
                *v = g.uniform(-0.5, 0.5);
            }
        }
        let mut b0 = [0.0; N_MAX];
        for (i, v) in b0.iter_mut().take(n).enumerate() {
            *v = 1.0 + i as f64;
        }
        let mut a = a0;
        let mut piv = [0; N_MAX];
        lu_factor(&mut a, n, &mut piv).unwrap();
        assert!(
            (0..n).any(|k| piv[k] != k),
            "test matrix should need pivoting"
        );
        let mut x = b0;
        lu_solve(&a, n, &piv, &mut x);
        for i in 0..n {
            let r: f64 = (0..n).map(|j| a0[i][j] * x[j]).sum::<f64>() - b0[i];
            assert!(r.abs() < 1e-12, "residual[{i}] = {r}");
        }
    }

    #[test]
    fn singular_matrix_is_reported() {
        let mut a = mat(&[&[1.0, 2.0], &[2.0, 4.0]]);
        let mut piv = [0; N_MAX];
        assert_eq!(lu_factor(&mut a, 2, &mut piv), Err(LuError));
        let mut z = mat(&[&[0.0]]);
        assert_eq!(lu_factor(&mut z, 1, &mut piv), Err(LuError));
        let mut nan = mat(&[&[f64::NAN]]);
        assert_eq!(lu_factor(&mut nan, 1, &mut piv), Err(LuError));
    }

    #[test]
    fn ignores_entries_outside_the_leading_block() {
        let mut a = mat(&[&[2.0, 0.0], &[0.0, 4.0]]);
        a[5][5] = f64::NAN;
        a[0][7] = 1e300;
        let mut piv = [0; N_MAX];
        lu_factor(&mut a, 2, &mut piv).unwrap();
        let mut b = [0.0; N_MAX];
        b[0] = 2.0;
        b[1] = 8.0;
        lu_solve(&a, 2, &piv, &mut b);
        assert_eq!((b[0], b[1]), (1.0, 2.0));
    }

    #[test]
    fn the_fixed_size_form_gives_the_same_bits() {
        // The integrator's N x N elimination against the leading-block one, on a matrix
        // that needs interchanges: same pivots, same factors, same solution, bit for bit.
        const N: usize = 7;
        let mut g = test_support::rng::Lcg(777);
        let mut a0 = [[0.0; N_MAX]; N_MAX];
        let mut a7 = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                let v = g.uniform(-1.0, 1.0) * if j == 3 { 1e6 } else { 1.0 };
                a0[i][j] = v;
                a7[i][j] = v;
            }
        }
        let (mut piv0, mut piv7) = ([0; N_MAX], [0; N]);
        lu_factor(&mut a0, N, &mut piv0).unwrap();
        factor(&mut a7, &mut piv7).unwrap();
        assert_eq!(&piv0[..N], &piv7[..]);
        assert!((0..N).any(|k| piv7[k] != k));
        let (mut b0, mut b7) = ([0.0; N_MAX], [0.0; N]);
        for i in 0..N {
            assert_eq!(&a0[i][..N], &a7[i][..]);
            b0[i] = g.uniform(-1.0, 1.0);
            b7[i] = b0[i];
        }
        lu_solve(&a0, N, &piv0, &mut b0);
        solve(&a7, &piv7, &mut b7);
        for i in 0..N {
            assert_eq!(b0[i].to_bits(), b7[i].to_bits());
        }
        let mut z = [[1.0, 2.0], [2.0, 4.0]];
        assert_eq!(factor(&mut z, &mut [0; 2]), Err(LuError));
    }
}
