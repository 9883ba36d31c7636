//! The sizing steps, each a closed-form first guess from the steady-state equations and a
//! refinement by re-simulation (see the parent module for which parameter each figure sets).

use std::f64::consts::PI;
use std::sync::Mutex;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};
use rayon::prelude::*;

use super::figures::{self, Conditions, LPM};
use super::{Datasheet, SizeError};
use servovalve::params::{self, Parameters};
use servovalve::valve::steady;
use servovalve_ident::lsq::{self, Scale};

/// How close each refinement gets before it stops: well inside every tolerance.
const REL_TOL: f64 = 2e-4;
/// The laps are searched within this fraction of the rated stroke (over- to underlap).
pub const LAP_RANGE: f64 = 0.05;
/// The model's bound on a lap (modelDescription.xml: x_i0 in [-1e-4, 1e-4] m).
const LAP_MAX: f64 = 1e-4;
/// The driver's current limit per rated current (the base set's 80 mA for 40 mA).
pub const I_MAX_PER_RATED: f64 = 2.0;
/// One degree of phase error weighs as much as 0.1 dB of gain error in the dynamic fit.
const DEG_PER_DB: f64 = 10.0;

fn model(figure: &'static str) -> impl Fn(servovalve::valve::ModelError) -> SizeError {
    move |e| SizeError::Model(format!("{figure}: {e}"))
}

/// The base set's rated current by the first-order steady state of the feedback spring:
/// `K_m i = 3 K_r l_re x_s_max`.
pub fn first_order_current(p: &Parameters) -> f64 {
    3.0 * p.K_r * (p.l_r + p.l_f - p.l_t / 2.0) * p.x_s_max / p.K_m
}

/// The driver's current limit for the datasheet: its `current_limit_mA` if it gives one,
/// else [`I_MAX_PER_RATED`] x the rated current.
pub fn current_limit(ds: &Datasheet) -> f64 {
    ds.current_limit_mA
        .map(|l| l * 1e-3)
        .unwrap_or(I_MAX_PER_RATED * ds.rated_current_mA.value * 1e-3)
}

/// The torque motor to first order for the rated current at the present stroke:
/// `K_m i = 3 K_r l_re x_s_max`, `K_b = K_m`. The metering step runs with it, so the
/// rated-flow run sees a torque motor that can hold the (possibly lengthened) stroke.
fn first_order_motor(p: &mut Parameters, i_rated: f64) {
    p.K_m = 3.0 * p.K_r * (p.l_r + p.l_f - p.l_t / 2.0) * p.x_s_max / i_rated;
    p.K_b = p.K_m;
}

/// The torque motor for the rated current: `K_m` from the first-order steady state, then
/// scaled until the simulated stroke at the rated current is the rated stroke. The
/// back-EMF constant `K_b` follows the torque constant (one coil: `K_b = K_m` in SI units);
/// the driver's limit `i_max` is set by the caller ([`current_limit`]).
pub fn torque_motor(
    p: &mut Parameters,
    c: &Conditions,
    i_rated: f64,
    log: &dyn Fn(&str),
) -> Result<(), SizeError> {
    first_order_motor(p, i_rated);
    for _ in 0..8 {
        p.K_b = p.K_m;
        check(p, "rated_current_mA")?;
        let s = figures::stroke_at_current(p, c, i_rated).map_err(model("rated current run"))?;
        log(&format!(
            "  K_m = {:.4} N m/A: {:.2} % of stroke at {:.1} mA",
            p.K_m,
            100.0 * s,
            1e3 * i_rated
        ));
        if (s - 1.0).abs() < REL_TOL {
            return Ok(());
        }
        // A NaN stroke must fail the check, which `s <= 0.0` would let through.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(s > 0.0) {
            return Err(SizeError::Unreachable {
                figure: "rated_current_mA",
                reason: format!(
                    "the spool does not move at the rated current (stroke {:.2} %)",
                    100.0 * s
                ),
            });
        }
        p.K_m /= s;
    }
    Ok(())
}

/// The flow per metering width at full stroke with the rated drop (m^3/s per m): exact for
/// the steady law, which is proportional to `w`.
#[allow(non_snake_case)]
fn flow_per_width(p: &Parameters, c: &Conditions) -> Result<f64, SizeError> {
    let v = servovalve::valve::Servovalve::new(*p).map_err(model("rated flow"))?;
    let m = &v.assembly().metering;
    let dp = 0.5 * c.drop;
    let q_A = m.flow(p.x_10 + p.x_s_max, dp) - m.flow(p.x_20 - p.x_s_max, dp);
    Ok(q_A / p.w)
}

fn set_laps(p: &mut Parameters, x: f64) {
    p.x_10 = x;
    p.x_20 = x;
    p.x_30 = x;
    p.x_40 = x;
}

fn check(p: &Parameters, figure: &'static str) -> Result<(), SizeError> {
    params::check(p)
        .map(|_| ())
        .map_err(|e| SizeError::Unreachable {
            figure,
            reason: format!("the parameter set it needs is not valid: {e}"),
        })
}

/// The metering width (and, if the flow needs it and the datasheet leaves the stroke free,
/// a longer stroke) for the rated flow at full stroke, the steady law alone.
fn width_closed_form(
    p: &mut Parameters,
    c: &Conditions,
    ds: &Datasheet,
    q_t: f64,
    stroke_ratio: f64,
) -> Result<(), SizeError> {
    for _ in 0..20 {
        let w = q_t / flow_per_width(p, c)?;
        let w_max = PI * p.d_s;
        if w <= w_max * (1.0 + 1e-9) {
            p.w = w;
            return Ok(());
        }
        if ds.stroke_mm.is_some() {
            return Err(SizeError::Unreachable {
                figure: "rated_flow_lpm",
                reason: format!(
                    "{} l/min at {} bar needs a metering width of {:.2} mm at the {} mm stroke, more than the spool's circumference pi d_s = {:.2} mm: give a longer stroke_mm (or none, and the sizing lengthens it)",
                    ds.rated_flow_lpm.value, ds.valve_drop_bar, 1e3 * w, ds.stroke_mm.unwrap_or(0.0), 1e3 * w_max
                ),
            });
        }
        // Full-circumference metering and a longer stroke (openings grow with the stroke).
        p.w = w_max;
        p.x_s_max *= w / w_max;
        p.x_s_stop = stroke_ratio * p.x_s_max;
        if p.x_s_stop > 1e-2 {
            return Err(SizeError::Unreachable {
                figure: "rated_flow_lpm",
                reason: format!(
                    "{} l/min at {} bar needs a stroke of {:.2} mm with full-circumference metering on the {:.2} mm spool, beyond the model's 10 mm end caps",
                    ds.rated_flow_lpm.value, ds.valve_drop_bar, 1e3 * p.x_s_max, 1e3 * p.d_s
                ),
            });
        }
    }
    Ok(())
}

/// The common lap of the four metering edges that gives the null leakage `target` (m^3/s),
/// by a bracketed root of the steady blocked-port leakage, searched within
/// [`LAP_RANGE`] of the stroke.
fn laps(p: &mut Parameters, c: &Conditions, target: f64) -> Result<(), SizeError> {
    let span = (LAP_RANGE * p.x_s_max).min(LAP_MAX);
    let leak = |p: &Parameters, x: f64| {
        let mut q = *p;
        set_laps(&mut q, x);
        figures::null_leakage(&q, c).map_err(model("null leakage"))
    };
    let (lo, pilot_lo) = leak(p, -span)?;
    let (hi, _) = leak(p, span)?;
    if target < lo {
        return Err(SizeError::Unreachable {
            figure: "null_leakage_lpm",
            reason: format!(
                "{:.3} l/min is below what this valve leaks even with an overlap of {:.1} um ({:.1} % of stroke): {:.3} l/min, of which the pilot stage takes {:.3} l/min at {:.0} bar (the base set's pilot geometry)",
                target * LPM, 1e6 * span, 100.0 * LAP_RANGE, lo * LPM, pilot_lo * LPM, (c.p_S - c.p_T) / 1e5
            ),
        });
    }
    if target > hi {
        return Err(SizeError::Unreachable {
            figure: "null_leakage_lpm",
            reason: format!(
                "{:.3} l/min is more than this valve leaks with an underlap of {:.1} um ({:.1} % of stroke): {:.3} l/min",
                target * LPM, 1e6 * span, 100.0 * LAP_RANGE, hi * LPM
            ),
        });
    }
    let mut failed = None;
    let x = steady::root(
        |x| match leak(p, x) {
            Ok((q, _)) => q - target,
            Err(e) => {
                failed.get_or_insert(e);
                0.0
            }
        },
        -span,
        span,
        1e-12,
    );
    if let Some(e) = failed {
        return Err(e);
    }
    set_laps(p, x);
    Ok(())
}

/// Metering width and laps for the rated flow and the null leakage: closed forms and the
/// steady leakage, then the width scaled by the simulated rated flow (the spool's static
/// error and the flow forces included) until it is within [`REL_TOL`].
pub fn metering(
    p: &mut Parameters,
    c: &Conditions,
    ds: &Datasheet,
    log: &dyn Fn(&str),
) -> Result<(), SizeError> {
    let q_t = ds.rated_flow_lpm.value / LPM;
    let leak_t = ds.null_leakage_lpm.value / LPM;
    let i_rated = ds.rated_current_mA.value * 1e-3;
    let stroke_ratio = p.x_s_stop / p.x_s_max;
    for _ in 0..3 {
        width_closed_form(p, c, ds, q_t, stroke_ratio)?;
        laps(p, c, leak_t)?;
    }
    first_order_motor(p, i_rated);
    log(&format!(
        "  closed form: w = {:.3} mm, stroke {:.3} mm, laps {:+.3} um",
        1e3 * p.w,
        1e3 * p.x_s_max,
        1e6 * p.x_10
    ));
    for _ in 0..8 {
        check(p, "rated_flow_lpm")?;
        let (q, err) = figures::rated_flow(p, c).map_err(model("rated flow run"))?;
        log(&format!(
            "  w = {:.4} mm: rated flow {:.3} l/min, static error {:.3} % of stroke",
            1e3 * p.w,
            q * LPM,
            100.0 * err
        ));
        if err.abs() > 0.01 {
            let limit = match ds.current_limit_mA {
                Some(_) => "the datasheet's current_limit_mA".to_string(),
                None => format!(
                    "{I_MAX_PER_RATED} x the rated current {} mA; a datasheet may give current_limit_mA",
                    ds.rated_current_mA.value
                ),
            };
            return Err(SizeError::Unreachable {
                figure: "rated_flow_lpm",
                reason: format!(
                    "at full command and {} bar the spool stays {:.1} % of stroke short (more than 1 %): the flow forces of {:.1} l/min need more than the current limit i_max = {:.0} mA ({limit}). Give a higher current limit or a larger spool (--param d_s=..., now {:.2} mm: more end area against the flow forces)",
                    ds.valve_drop_bar, 100.0 * err, q * LPM, 1e3 * p.i_max, 1e3 * p.d_s
                ),
            });
        }
        if (q / q_t - 1.0).abs() < REL_TOL {
            return Ok(());
        }
        let w = p.w * q_t / q;
        if w > PI * p.d_s * (1.0 + 1e-9) {
            // The flow forces' static error cost some opening: a little more stroke.
            p.x_s_max *= w / (PI * p.d_s);
            p.x_s_stop = stroke_ratio * p.x_s_max;
            p.w = PI * p.d_s;
        } else {
            p.w = w;
        }
        first_order_motor(p, i_rated);
        laps(p, c, leak_t)?;
    }
    Ok(())
}

/// The spool-loop gain `K_p` (with `K_I` in the base set's ratio, the PI zero kept on the
/// feedback-spring pole) and the armature damping `B_f` for the -90 deg frequency and the
/// damping: a coarse grid around the start, then Levenberg-Marquardt on the 5 % sine test
/// at the target frequency (phase -90 deg, amplitude ratio 1 / (2 zeta) there).
pub fn dynamics(
    p: &mut Parameters,
    c: &Conditions,
    ds: &Datasheet,
    base: &Parameters,
    log: &dyn Fn(&str),
) -> Result<String, SizeError> {
    let f_t = ds.f_90_Hz.value;
    let g_t = figures::gain_of(ds.damping.value);
    let ki_per_kp = if base.K_p > 0.0 {
        base.K_I / base.K_p
    } else {
        0.0
    };
    let fit = Fit {
        p: *p,
        c: *c,
        f_t,
        g_t,
        ki_per_kp,
        start: [p.K_p, p.B_f],
        theta: [0.0, 0.0],
        cache: Mutex::new(None),
    };
    // Coarse grid of K_p and B_f factors around the start.
    let kp: [f64; 7] = [0.3, 0.45, 0.7, 1.0, 1.4, 2.1, 3.2];
    let bf: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];
    let grid: Vec<[f64; 2]> = kp
        .iter()
        .flat_map(|a| bf.iter().map(move |b| [a.ln(), b.ln()]))
        .collect();
    let costs: Vec<f64> = grid
        .par_iter()
        .map(|t| {
            fit.eval(t)
                .map(|r| r.norm_squared())
                .unwrap_or(f64::INFINITY)
        })
        .collect();
    let (best, cost) = costs
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, c)| (k, *c))
        .expect("a non-empty grid");
    if !cost.is_finite() {
        return Err(SizeError::Model(format!(
            "the sine test at {f_t} Hz failed for every trial spool-loop gain"
        )));
    }
    let mut fit = fit;
    fit.theta = grid[best];
    log(&format!(
        "  grid start: K_p = {:.0} A/m, B_f = {:.3e} N m s/rad (residual {:.3})",
        fit.value(0),
        fit.value(1),
        cost.sqrt()
    ));
    let (fit, report) = LevenbergMarquardt::new()
        .with_patience(30)
        .with_stepbound(1.0)
        .minimize(fit);
    let stop = lsq::termination_text(&report.termination);
    fit.apply(p, &fit.theta);
    let r = fit.eval(&fit.theta);
    log(&format!(
        "  Levenberg-Marquardt ({stop}, {} evaluations): K_p = {:.0} A/m, K_I = {:.4e} A/(m s), B_f = {:.4e} N m s/rad, residual {}",
        report.number_of_evaluations,
        p.K_p,
        p.K_I,
        p.B_f,
        r.map(|r| format!("{:.2e}", r.norm())).unwrap_or_else(|| "-".into())
    ));
    Ok(stop)
}

/// The last residual the fit evaluated, by its coordinates.
type ResidualCache = Mutex<Option<([f64; 2], Option<DVector<f64>>)>>;

/// The dynamic fit: coordinates ln(K_p / start), ln(B_f / start) within a factor 30.
struct Fit {
    p: Parameters,
    c: Conditions,
    f_t: f64,
    g_t: f64,
    ki_per_kp: f64,
    start: [f64; 2],
    theta: [f64; 2],
    cache: ResidualCache,
}

impl Fit {
    const BOUND: f64 = 3.401_197_381_662_155; // ln 30
    fn clamp(t: &[f64; 2]) -> [f64; 2] {
        [
            t[0].clamp(-Self::BOUND, Self::BOUND),
            t[1].clamp(-Self::BOUND, Self::BOUND),
        ]
    }
    fn value(&self, k: usize) -> f64 {
        Scale::Log.value(self.start[k], self.theta[k])
    }
    fn apply(&self, p: &mut Parameters, theta: &[f64; 2]) {
        let t = Self::clamp(theta);
        p.K_p = Scale::Log.value(self.start[0], t[0]).min(1e7);
        p.K_I = self.ki_per_kp * p.K_p;
        p.B_f = Scale::Log.value(self.start[1], t[1]).min(1.0);
    }
    /// Residuals: phase error (deg / DEG_PER_DB) and gain error (dB) at the target.
    fn eval(&self, theta: &[f64; 2]) -> Option<DVector<f64>> {
        let mut p = self.p;
        self.apply(&mut p, theta);
        let (g, ph) = figures::response_at(&p, &self.c, self.f_t).ok()?;
        Some(DVector::from_vec(vec![
            (ph + 90.0) / DEG_PER_DB,
            g - self.g_t,
        ]))
    }
    fn cached(&self, theta: &[f64; 2]) -> Option<DVector<f64>> {
        let mut cache = self.cache.lock().expect("the cache is never poisoned");
        if let Some((t, r)) = &*cache {
            if t == theta {
                return r.clone();
            }
        }
        let r = self.eval(theta);
        *cache = Some((*theta, r.clone()));
        r
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Fit {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;
    fn set_params(&mut self, x: &DVector<f64>) {
        self.theta = Self::clamp(&[x[0], x[1]]);
    }
    fn params(&self) -> DVector<f64> {
        DVector::from_row_slice(&self.theta)
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        self.cached(&self.theta)
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let r0 = self.cached(&self.theta)?;
        let h = 0.02;
        let cols: Vec<Option<DVector<f64>>> = (0..2)
            .into_par_iter()
            .map(|k| {
                let mut t = self.theta;
                // Step inward at a bound.
                t[k] += if t[k] + h > Self::BOUND { -h } else { h };
                let d = t[k] - self.theta[k];
                self.eval(&t).map(|r| (r - &r0) / d)
            })
            .collect();
        let mut j = DMatrix::zeros(2, 2);
        for (k, c) in cols.into_iter().enumerate() {
            j.set_column(k, &c?);
        }
        Some(j)
    }
}
