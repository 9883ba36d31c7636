//! Test problems with exact solutions shared by the solver tests (`mod common;` in solver.rs
//! for Rodas4, solver_rosw.rs for ROS34PW2, fingerprint.rs).
#![allow(dead_code, clippy::needless_range_loop)]

use ode::OdeSystem;

/// x' = A x with A = H diag(lambda) H, H the Householder reflection of v (H = H^-1), so
/// x(t) = H diag(exp(lambda t)) H x0 exactly.
pub struct StiffLinear {
    pub a: [[f64; 6]; 6],
    pub h: [[f64; 6]; 6],
    pub lambda: [f64; 6],
}
impl StiffLinear {
    pub fn new() -> Self {
        let v = [1.0, -2.0, 3.0, 1.0, -1.0, 2.0];
        let vv: f64 = v.iter().map(|a| a * a).sum();
        let mut h = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                h[i][j] = if i == j { 1.0 } else { 0.0 } - 2.0 * v[i] * v[j] / vv;
            }
        }
        let lambda = [-1.0, -7.0, -50.0, -800.0, -1.0e4, -3.0e5];
        let mut a = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                a[i][j] = (0..6).map(|k| h[i][k] * lambda[k] * h[k][j]).sum();
            }
        }
        StiffLinear { a, h, lambda }
    }
    pub fn exact(&self, x0: &[f64], t: f64) -> [f64; 6] {
        let mut z = [0.0; 6];
        for k in 0..6 {
            z[k] = (0..6).map(|j| self.h[k][j] * x0[j]).sum::<f64>() * (self.lambda[k] * t).exp();
        }
        let mut x = [0.0; 6];
        for i in 0..6 {
            x[i] = (0..6).map(|k| self.h[i][k] * z[k]).sum();
        }
        x
    }
}
impl OdeSystem for StiffLinear {
    fn dim(&self) -> usize {
        6
    }
    fn rhs(&self, _t: f64, x: &[f64], d: &mut [f64]) {
        for i in 0..6 {
            d[i] = (0..6).map(|j| self.a[i][j] * x[j]).sum();
        }
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// Prothero-Robinson: y' = -L (y - g(t)) + g'(t), g = sin(t) + 1, exact y = g.
pub struct ProtheroRobinson {
    pub l: f64,
}
impl OdeSystem for ProtheroRobinson {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, x: &[f64], d: &mut [f64]) {
        d[0] = -self.l * (x[0] - (t.sin() + 1.0)) + t.cos();
    }
}
