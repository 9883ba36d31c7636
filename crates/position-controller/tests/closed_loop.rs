//! The controller closing a loop around an ideal valve-controlled cylinder (an integrator,
//! `dx/dt = K_v u`), co-simulated at a short step against the closed-form responses: the
//! saturated ramp at `K_v u_max`, the P loop's exponential, and the PI loop's second-order
//! error decay.

use position_controller::{Parameters, PositionController};

const K_V: f64 = 0.04; // m/s per V

/// Runs the loop with the plant integrated exactly over each step (command held); returns
/// (t, x_p) samples.
fn run(p: Parameters, x0: f64, h: f64, n: usize) -> Vec<(f64, f64)> {
    let mut c = PositionController::new(p).unwrap();
    c.initialize(0.0);
    let mut x = x0;
    let mut out = vec![(0.0, x)];
    for k in 0..n {
        let mut u = c.inputs();
        u.x_p = x;
        c.set_inputs(u).unwrap();
        let cmd = c.outputs().u_cmd;
        c.advance_to((k + 1) as f64 * h).unwrap();
        x += K_V * cmd * h;
        out.push(((k + 1) as f64 * h, x));
    }
    out
}

fn step(dx: f64) -> Parameters {
    Parameters {
        x_ref0: 0.1,
        dx_ref: dx,
        t_ref: 0.0,
        T_ref: 0.0,
        ..Default::default()
    }
}

#[test]
fn a_small_step_settles_as_the_p_loops_exponential() {
    let p = step(0.005);
    let k = p.K_p * K_V; // 40 1/s
    let h = 1e-5;
    for (t, x) in run(p, 0.1, h, 10_000) {
        let exact = 0.105 - 0.005 * (-k * t).exp();
        // Euler at h: the error stays below k h of the step's size.
        assert!(
            (x - exact).abs() < 2.0 * k * h * 0.005,
            "t = {t}: {x} vs {exact}"
        );
    }
}

#[test]
fn a_large_step_ramps_at_the_saturated_speed_until_the_error_is_u_max_over_k_p() {
    let p = step(0.05);
    let h = 1e-5;
    let run = run(p, 0.1, h, 20_000);
    let v_max = K_V * p.u_max;
    // 40 mm at 0.4 m/s: the error is u_max / K_p = 10 mm after 0.1 s, then decays as the
    // P loop's exponential.
    let e_sat = p.u_max / p.K_p;
    let t_sat = (0.05 - e_sat) / v_max;
    let k = p.K_p * K_V;
    for &(t, x) in &run {
        if t <= t_sat - h {
            assert!((x - (0.1 + v_max * t)).abs() < 1e-12, "t = {t}: {x}");
        } else if t > t_sat + h {
            let e = e_sat * (-k * (t - t_sat)).exp();
            assert!(
                ((0.15 - x) - e).abs() < 2.0 * k * h * e_sat,
                "t = {t}: {} vs {e}",
                0.15 - x
            );
        }
    }
}

#[test]
fn with_integral_action_the_error_decays_as_the_second_order_closed_form() {
    let mut p = step(0.002);
    p.K_i = 20000.0; // e'' + K_v K_p e' + K_v K_i e = 0, a = 40, b = 800: roots -20 +- 20i
    let (a, b) = (K_V * p.K_p, K_V * p.K_i);
    let sigma = a / 2.0;
    let omega = (b - sigma * sigma).sqrt();
    // e(0) = 0.002, e'(0) = -K_v K_p e(0) (the P part acts at once, z(0) = 0).
    let e0 = 0.002;
    let de0 = -a * e0;
    let h = 2e-6;
    for (t, x) in run(p, 0.1, h, 100_000) {
        let e = (-sigma * t).exp()
            * (e0 * (omega * t).cos() + (de0 + sigma * e0) / omega * (omega * t).sin());
        assert!(
            ((0.102 - x) - e).abs() < 2e-3 * e0,
            "t = {t}: e = {} vs {e}",
            0.102 - x
        );
    }
}
