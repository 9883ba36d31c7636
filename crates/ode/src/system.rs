//! What the integrator integrates: a system `dx/dt = f(t, x)` of at most [`N_MAX`] states
//! on stack arrays, and the optional pieces of its linearization it can supply.
//!
//! The integrator works on arrays of exactly `dim()` states (one compiled copy per size), so
//! a system that writes its Jacobian through [`OdeSystem::linearization_rows`] or
//! [`OdeSystem::jacobian_rows`] (a dense `dim() x dim()` block) costs no zeroing or copying
//! of an [`N_MAX`] square matrix; the [`Matrix`] forms stay for the systems written against
//! them (the defaults of the row forms call them).

/// Largest number of states the integrator handles (the servovalve uses fewer; the rest is
/// room for the extensions of `effects.md`).
pub const N_MAX: usize = 16;

/// A state-sized stack vector.
pub type Vector = [f64; N_MAX];
/// A state-sized stack matrix, row major: `m[row][col]`.
pub type Matrix = [[f64; N_MAX]; N_MAX];

/// A system of ordinary differential equations `dx/dt = f(t, x)`.
pub trait OdeSystem {
    /// Number of active states, at most [`N_MAX`]. Only the first `dim()` entries of the
    /// slices passed to [`OdeSystem::rhs`] are meaningful.
    fn dim(&self) -> usize;
    /// Writes `f(t, x)` into `dxdt` (both of length `dim()`).
    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]);
    /// True if `f` does not depend on `t` (e.g. the valve with its inputs held during a
    /// call). The integrator then skips the one evaluation per step that estimates `df/dt`.
    /// The default, `false`, is always correct.
    fn is_autonomous(&self) -> bool {
        false
    }
    /// Writes the exact Jacobian `df/dx` into the leading `dim() x dim()` block of `jac`
    /// (`jac[i][j] = df_i/dx_j`) and returns true, or returns false (the default) to let the
    /// integrator form it by forward differences.
    fn jacobian(&self, t: f64, x: &[f64], jac: &mut Matrix) -> bool {
        let _ = (t, x, jac);
        false
    }
    /// Writes `f(t, x)` into `dxdt`, the exact `df/dx` into `jac` and the exact `df/dt`
    /// into `f_t` (zeros for an autonomous system) in one pass, and returns true; or
    /// returns false (the default), writing nothing, to let the integrator use
    /// [`OdeSystem::rhs`], [`OdeSystem::jacobian`] and differences. A system whose
    /// Jacobian shares most of its work with `f` (the valve's) saves that work here.
    /// Only [`Method::Rodas4`](crate::Method::Rodas4) asks for it.
    fn linearization(
        &self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        jac: &mut Matrix,
        f_t: &mut [f64],
    ) -> bool {
        let _ = (t, x, dxdt, jac, f_t);
        false
    }
    /// [`OdeSystem::jacobian`] into a dense row-major `dim() x dim()` block
    /// (`jac[i * dim() + j] = df_i/dx_j`), all zeros on entry. The default calls
    /// [`OdeSystem::jacobian`] with a zeroed [`Matrix`] and copies its leading block; a
    /// system that overrides this must give the same values.
    fn jacobian_rows(&self, t: f64, x: &[f64], jac: &mut [f64]) -> bool {
        let n = self.dim();
        let mut m = [[0.0; N_MAX]; N_MAX];
        if !self.jacobian(t, x, &mut m) {
            return false;
        }
        copy_block(&m, n, jac);
        true
    }
    /// [`OdeSystem::linearization`] with the Jacobian into a dense row-major
    /// `dim() x dim()` block as [`OdeSystem::jacobian_rows`] (zeros on entry). The default
    /// calls [`OdeSystem::linearization`] with a zeroed [`Matrix`] and copies its leading
    /// block; a system that overrides this must give the same values.
    fn linearization_rows(
        &self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        jac: &mut [f64],
        f_t: &mut [f64],
    ) -> bool {
        let n = self.dim();
        let mut m = [[0.0; N_MAX]; N_MAX];
        if !self.linearization(t, x, dxdt, &mut m, f_t) {
            return false;
        }
        copy_block(&m, n, jac);
        true
    }
}

/// The leading `n x n` block of `m` into the row-major slice `out` (`n * n` long).
fn copy_block(m: &Matrix, n: usize, out: &mut [f64]) {
    for (row, dst) in m.iter().zip(out.chunks_exact_mut(n.max(1))).take(n) {
        dst.copy_from_slice(&row[..n]);
    }
}
