//! A C-ABI view of the model's right-hand side and of the standard benchmark case, for
//! `tools/scipy_compare.py` (ctypes): SciPy's integrators then step the very equations the
//! project's solver steps. Built as a shared library by
//! `cargo build --release --example rhs_ffi` (target/release/examples/librhs_ffi.so).
//! Not part of the FMU. Every entry point checks its pointers and never lets a panic out.

use std::panic::catch_unwind;

use servovalve::params::Parameters;
use servovalve::solver::{Matrix, Method, N_MAX};
use servovalve::valve::{Inputs, Servovalve};

/// The model with its inputs, as the script holds it.
pub struct Model {
    valve: Servovalve,
    u: Inputs,
}

fn inputs_from(u: &[f64]) -> Inputs {
    Inputs {
        u_cmd: u[0],
        i_in: u[1],
        p_S: u[2],
        p_T: u[3],
        p_A: u[4],
        p_B: u[5],
        ..Inputs::default()
    }
}

/// A model with the default parameters and relative tolerance `rtol`, or null.
#[no_mangle]
pub extern "C" fn sv_new(rtol: f64) -> *mut Model {
    catch_unwind(|| {
        let p = Parameters {
            rtol,
            ..Default::default()
        };
        match Servovalve::new(p) {
            Ok(valve) => Box::into_raw(Box::new(Model {
                valve,
                u: Inputs::default(),
            })),
            Err(_) => std::ptr::null_mut(),
        }
    })
    .unwrap_or(std::ptr::null_mut())
}

/// Frees a model from `sv_new` (null is ignored).
///
/// # Safety
/// `m` must come from `sv_new` and not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn sv_free(m: *mut Model) {
    if !m.is_null() {
        drop(unsafe { Box::from_raw(m) });
    }
}

/// Number of states, or 0 for a null model.
///
/// # Safety
/// `m` is null or from `sv_new`.
#[no_mangle]
pub unsafe extern "C" fn sv_dim(m: *const Model) -> usize {
    match unsafe { m.as_ref() } {
        Some(m) => m.valve.state().len(),
        None => 0,
    }
}

/// Sets the six inputs (u_cmd, i_in, p_S, p_T, p_A, p_B); with `init` != 0 also puts the
/// state at the null equilibrium for them and writes it to `x` (dim values). Returns 0, or
/// -1 on a bad argument.
///
/// # Safety
/// `m` from `sv_new`; `u` points to 6 values; `x` to `sv_dim` values (if `init`).
#[no_mangle]
pub unsafe extern "C" fn sv_set_inputs(
    m: *mut Model,
    u: *const f64,
    init: i32,
    x: *mut f64,
) -> i32 {
    let (Some(m), false) = (unsafe { m.as_mut() }, u.is_null()) else {
        return -1;
    };
    let u = inputs_from(unsafe { std::slice::from_raw_parts(u, 6) });
    catch_unwind(std::panic::AssertUnwindSafe(|| {
        if m.valve.set_inputs(u).is_err() {
            return -1;
        }
        m.u = u;
        if init != 0 {
            if x.is_null() {
                return -1;
            }
            m.valve.initialize(0.0);
            let s = m.valve.state();
            unsafe { std::slice::from_raw_parts_mut(x, s.len()) }.copy_from_slice(s);
        }
        0
    }))
    .unwrap_or(-1)
}

/// dx/dt at state `x` with the inputs set; with `jac` non-null also the Jacobian, row
/// major (dim x dim). Returns 0, or -1 on a bad argument.
///
/// # Safety
/// `m` from `sv_new`; `x`, `dx` point to `sv_dim` values, `jac` to `dim * dim` or is null.
#[no_mangle]
pub unsafe extern "C" fn sv_rhs(
    m: *const Model,
    x: *const f64,
    dx: *mut f64,
    jac: *mut f64,
) -> i32 {
    let (Some(m), false, false) = (unsafe { m.as_ref() }, x.is_null(), dx.is_null()) else {
        return -1;
    };
    let asm = m.valve.assembly();
    let n = asm.layout.n;
    let x = unsafe { std::slice::from_raw_parts(x, n) };
    let dx = unsafe { std::slice::from_raw_parts_mut(dx, n) };
    catch_unwind(std::panic::AssertUnwindSafe(|| {
        if jac.is_null() {
            let e = asm.evaluate(&m.u, x);
            asm.derivatives(&e, dx);
        } else {
            let mut j: Matrix = [[0.0; N_MAX]; N_MAX];
            let mut f_t = [0.0; N_MAX];
            let e = asm.jacobian(&m.u, &Inputs::ZERO, x, &mut j, &mut f_t);
            asm.derivatives(&e, dx);
            let out = unsafe { std::slice::from_raw_parts_mut(jac, n * n) };
            for r in 0..n {
                out[r * n..(r + 1) * n].copy_from_slice(&j[r][..n]);
            }
        }
        0
    }))
    .unwrap_or(-1)
}

/// The benchmark's standard case run by the project's solver: `steps` communication steps
/// of `h` with the inputs `u(t_k)` of a sine command (amplitude `u_amp` V, `f` Hz) held,
/// method 0 = Rodas4 (default), 1 = ROS34PW2, 2 = the old Rodas4; writes x_s after each step
/// to `x_s` and the work counters (steps, rejected, rhs, jac, lu) to `work`. Returns 0, or
/// -1 if the solver failed.
///
/// # Safety
/// `x_s` points to `steps` values, `work` to 5.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn sv_run_sine(
    method: i32,
    rtol: f64,
    steps: usize,
    h: f64,
    u_amp: f64,
    f: f64,
    x_s: *mut f64,
    work: *mut u64,
) -> i32 {
    if x_s.is_null() || work.is_null() {
        return -1;
    }
    let out = unsafe { std::slice::from_raw_parts_mut(x_s, steps) };
    let work = unsafe { std::slice::from_raw_parts_mut(work, 5) };
    catch_unwind(std::panic::AssertUnwindSafe(|| {
        let p = Parameters {
            rtol,
            ..Default::default()
        };
        let Ok(mut v) = Servovalve::new(p) else {
            return -1;
        };
        v.set_solver_method(match method {
            1 => Method::Ros34Pw2,
            2 => Method::Rodas4Classic,
            _ => Method::Rodas4,
        });
        for (k, o) in out.iter_mut().enumerate() {
            let t = k as f64 * h;
            let u = Inputs {
                u_cmd: u_amp * (2.0 * std::f64::consts::PI * f * t).sin(),
                i_in: 0.0,
                p_S: 211e5,
                p_T: 1e5,
                p_A: 106e5,
                p_B: 106e5,
                ..Inputs::default()
            };
            if v.set_inputs(u).is_err() || v.advance_to((k + 1) as f64 * h).is_err() {
                return -1;
            }
            *o = v.outputs().x_s;
        }
        let s = v.stats();
        work.copy_from_slice(&[s.steps, s.rejected, s.rhs_evals, s.jac_evals, s.lu_decomps]);
        0
    }))
    .unwrap_or(-1)
}
