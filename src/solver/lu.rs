//! Partially pivoted LU on stack matrices (to be written).
use super::{Matrix, Vector};

/// The matrix is singular to working precision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LuError;

/// Factors the leading n x n block of `a` in place (L below the diagonal, U on and above),
/// recording the row permutation in `piv`.
pub fn lu_factor(a: &mut Matrix, n: usize, piv: &mut [usize; super::N_MAX]) -> Result<(), LuError> { let _ = (a, n, piv); todo!() }
/// Solves A x = b for the factored A, overwriting b (leading n entries).
pub fn lu_solve(a: &Matrix, n: usize, piv: &[usize; super::N_MAX], b: &mut Vector) { let _ = (a, n, piv, b); todo!() }
