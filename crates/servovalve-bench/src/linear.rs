//! The valve as a linear state-space model at an operating point (`servovalve linearize`).
//!
//! A control engineer designs the loop around the valve with `A, B, C, D`: the operating
//! point is the steady state the valve settles to at the given command and port pressures
//! (simulated, then polished by Newton's method on `f(x) = 0` with the analytic Jacobian),
//! and the matrices are the model's own analytic partial derivatives there
//! ([`servovalve::valve::jacobian::Linearization`]), not differences. States, inputs and
//! outputs are named with SI units; the poles are the eigenvalues of `A`.
//!
//! What a linear model can and cannot say: it is exact for small signals about a point
//! where the laws are smooth. At null with lapped edges the metering flow gain changes
//! within a few micrometres, so the model holds for amplitudes inside the laps: the
//! spool-position Bode plot matches the sine test at 0.25 % stroke (1 um) within 0.002 dB
//! and 0.02 deg up to 800 Hz, while at 1 % the nonlinear valve is 0.06 dB lower
//! (`tests/linear.rs`, against [`crate::frf::sine_test`]).
//!
//! ```
//! use servovalve::params::Parameters;
//! use servovalve::valve::Inputs;
//! use servovalve_bench::linear;
//!
//! let p = Parameters::default();
//! let u = Inputs { u_cmd: 0.0, p_A: 10.6e6, p_B: 10.6e6, ..Inputs::default() };
//! let ss = linear::linearize(&p, &u).unwrap();
//! // The spool-position response to the command at 100 Hz (x_s per volt).
//! let g = ss.frequency_response(100.0, "u_cmd", "x_s").unwrap();
//! assert!(g.norm() > 0.0);
//! ```

use nalgebra::{Complex, DMatrix, DVector};
use serde_json::{json, Value};

use servovalve::params::Parameters;
use servovalve::valve::jacobian::Linearization;
use servovalve::valve::{Inputs, ModelError, Servovalve};

/// How long the valve is simulated toward its steady state before Newton's polish (s).
const SETTLE_S: f64 = 0.2;
/// Newton iterations at most, and the scaled residual it must reach.
const NEWTON_MAX: usize = 20;
const NEWTON_TOL: f64 = 1e-9;

/// Why no linear model was made.
#[derive(Debug, Clone, PartialEq)]
pub enum LinearError {
    /// The operating point is not one the linearisation covers (TLM port modes, an input
    /// outside its range): what and why.
    Unsupported(String),
    /// The model refused the parameters or an input, or its solver failed.
    Model(ModelError),
    /// No steady state: the scaled residual `|f(x)|` that remained.
    NoSteadyState { residual: f64 },
}

impl std::fmt::Display for LinearError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LinearError::Unsupported(s) => write!(f, "{s}"),
            LinearError::Model(e) => write!(f, "{e}"),
            LinearError::NoSteadyState { residual } => write!(
                f,
                "the valve has no steady state at these inputs (scaled residual {residual:.3e} after {SETTLE_S} s and Newton's method); a linear model needs one"
            ),
        }
    }
}

impl std::error::Error for LinearError {}

impl From<ModelError> for LinearError {
    fn from(e: ModelError) -> Self {
        LinearError::Model(e)
    }
}

/// The linear model with its operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    pub lin: Linearization,
    /// The inputs, states and outputs at the operating point.
    pub u0: Vec<f64>,
    pub x0: Vec<f64>,
    pub y0: Vec<f64>,
    /// `|f(x0)|` scaled by each state's typical magnitude (per second).
    pub residual: f64,
}

/// The steady state at inputs `u` and the linear model there.
pub fn linearize(params: &Parameters, u: &Inputs) -> Result<StateSpace, LinearError> {
    if params.port_mode != 0 {
        return Err(LinearError::Unsupported(format!(
            "port_mode = {}: the linear model is for plain pressure ports (port_mode = 0); with TLM ports the pressures are the line's, not inputs",
            params.port_mode
        )));
    }
    let mut v = Servovalve::new(*params)?;
    v.set_inputs(*u)?;
    v.initialize(0.0);
    for k in 1..=200 {
        v.advance_to(k as f64 * SETTLE_S / 200.0)?;
    }
    let asm = v.assembly();
    let n = asm.layout.n;
    let scale = asm.layout.scales();
    let u_now = v.inputs_now();
    let mut x: Vec<f64> = v.state().to_vec();
    let residual = |x: &[f64]| {
        let e = asm.evaluate(&u_now, x);
        let mut f = vec![0.0; servovalve::solver::N_MAX];
        asm.derivatives(&e, &mut f);
        f.truncate(n);
        f
    };
    let norm = |f: &[f64]| {
        f.iter()
            .zip(scale.iter())
            .map(|(f, s)| (f / s).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let mut f = residual(&x);
    for _ in 0..NEWTON_MAX {
        if norm(&f) < NEWTON_TOL {
            break;
        }
        let lin = asm.linearization(&u_now, &x);
        let a = DMatrix::from_fn(n, n, |i, j| lin.a[i][j]);
        let Some(dx) = a.lu().solve(&DVector::from_column_slice(&f)) else {
            break;
        };
        let trial: Vec<f64> = x.iter().zip(dx.iter()).map(|(x, d)| x - d).collect();
        let f_trial = residual(&trial);
        // NaN-aware: a non-finite trial is no decrease.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(norm(&f_trial) < norm(&f)) {
            break;
        }
        x = trial;
        f = f_trial;
    }
    let r = norm(&f);
    // A steady state: every rate below a millionth of its state's typical magnitude per
    // second (the simulated settling alone reaches about 1e-3 of that).
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(r < 1e-6) {
        return Err(LinearError::NoSteadyState { residual: r });
    }
    let lin = asm.linearization(&u_now, &x);
    let e = asm.evaluate(&u_now, &x);
    let input_value = |name: &str| match name {
        "u_cmd" => u_now.u_cmd,
        "i_in" => u_now.i_in,
        "p_S" => u_now.p_S,
        "p_T" => u_now.p_T,
        "p_A" => u_now.p_A,
        _ => u_now.p_B,
    };
    let output_value = |name: &str| match name {
        "q_A" => e.q_A,
        "q_B" => e.q_B,
        "q_S" => e.q_S,
        "q_T" => e.q_T,
        "x_s" => e.x_s,
        _ => e.i_tm,
    };
    Ok(StateSpace {
        u0: lin.inputs.iter().map(|(n, _)| input_value(n)).collect(),
        y0: lin.outputs.iter().map(|(n, _)| output_value(n)).collect(),
        x0: x,
        residual: r,
        lin,
    })
}

impl StateSpace {
    fn index(
        list: &[(&'static str, &'static str)],
        name: &str,
        what: &str,
    ) -> Result<usize, String> {
        list.iter().position(|(n, _)| *n == name).ok_or_else(|| {
            let known: Vec<&str> = list.iter().map(|(n, _)| *n).collect();
            format!("no {what} '{name}' (known: {})", known.join(", "))
        })
    }

    /// `G(j 2 pi f) = C (j 2 pi f I - A)^-1 B + D` from `input` to `output`.
    pub fn frequency_response(
        &self,
        f: f64,
        input: &str,
        output: &str,
    ) -> Result<Complex<f64>, String> {
        let j = Self::index(&self.lin.inputs, input, "input")?;
        let i = Self::index(&self.lin.outputs, output, "output")?;
        let n = self.x0.len();
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let m = DMatrix::from_fn(n, n, |r, c| {
            let a = Complex::new(self.lin.a[r][c], 0.0);
            if r == c {
                s - a
            } else {
                -a
            }
        });
        let b = DVector::from_fn(n, |r, _| Complex::new(self.lin.b[r][j], 0.0));
        let z = m
            .lu()
            .solve(&b)
            .ok_or_else(|| format!("s I - A is singular at {f} Hz"))?;
        let c_row: Complex<f64> = (0..n).map(|k| z[k] * self.lin.c[i][k]).sum();
        Ok(c_row + self.lin.d[i][j])
    }

    /// The eigenvalues of `A` (1/s), sorted by real part then imaginary part.
    pub fn poles(&self) -> Vec<Complex<f64>> {
        let n = self.x0.len();
        let a = DMatrix::from_fn(n, n, |r, c| self.lin.a[r][c]);
        let mut p: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
        p.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        p
    }

    /// The model as JSON: names with units, operating point, matrices (row-major), poles.
    pub fn to_json(&self) -> Value {
        let names = |l: &[(&str, &str)]| -> Vec<Value> {
            l.iter()
                .map(|(n, u)| json!({"name": n, "unit": u}))
                .collect()
        };
        json!({
            "form": "dx/dt = A dx + B du, dy = C dx + D du (deviations from the operating point, SI units)",
            "states": names(&self.lin.states),
            "inputs": names(&self.lin.inputs),
            "outputs": names(&self.lin.outputs),
            "operating_point": {"x": self.x0, "u": self.u0, "y": self.y0, "scaled_residual": self.residual},
            "A": self.lin.a, "B": self.lin.b, "C": self.lin.c, "D": self.lin.d,
            "poles": self.poles().iter().map(|p| json!({"re": p.re, "im": p.im})).collect::<Vec<_>>(),
        })
    }

    /// The model as CSV: one line per matrix element, `matrix,row,column,value`, with the
    /// row's and the column's names (the operating point as matrices x0, u0, y0).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("matrix,row,column,value\n");
        let mut put = |m: &str, rows: &[(&str, &str)], cols: &[(&str, &str)], v: &[Vec<f64>]| {
            for (r, row) in rows.iter().enumerate() {
                for (c, col) in cols.iter().enumerate() {
                    s.push_str(&format!("{m},{},{},{:e}\n", row.0, col.0, v[r][c]));
                }
            }
        };
        let l = &self.lin;
        put("A", &l.states, &l.states, &l.a);
        put("B", &l.states, &l.inputs, &l.b);
        put("C", &l.outputs, &l.states, &l.c);
        put("D", &l.outputs, &l.inputs, &l.d);
        let one = [("value", "")];
        let col = |v: &[f64]| v.iter().map(|x| vec![*x]).collect::<Vec<_>>();
        put("x0", &l.states, &one, &col(&self.x0));
        put("u0", &l.inputs, &one, &col(&self.u0));
        put("y0", &l.outputs, &one, &col(&self.y0));
        s
    }
}
