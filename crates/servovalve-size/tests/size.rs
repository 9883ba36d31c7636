//! `servovalve size` on the shipped datasheets (tools/datasheets): every catalogue figure of
//! the sized set is measured again here, by runs written for this test (not the sizing's
//! own measurement code), and must be within the datasheet's tolerance:
//!
//! - rated flow: full command held 60 ms, A joined to B (half the drop per land);
//! - rated current: direct current drive at the rated current, ports re-blocked before
//!   every step by [`blocked_port_leakage`]'s port pressures, the current that would hold
//!   full stroke to first order (`i / (x_s / x_s_max)`);
//! - null leakage: a *dynamic* run at zero command with the ports re-blocked before every
//!   step, the FMU output q_T (the sizing uses the steady-state solve);
//! - f_90 and damping: the 5 % sine tests on tools/demo.py's grid (28 log-spaced points, 20
//!   Hz to 4 kHz), the first -90 deg crossing interpolated in log frequency, then one sine
//!   test there for the amplitude ratio (damping = 1 / (2 ratio)).
//!
//! A datasheet that cannot be met must fail, naming the figure.
//!
//! Checked to fail: with the sizing's damping definition off by 14 % (0.57 instead of 0.5
//! over the amplitude ratio, consistently in its target and its own check), the small
//! valve's damping measured here is 12.3 % off and the test fails.

use std::path::Path;

use servovalve::params::Parameters;
use servovalve::valve::{blocked_port_leakage, Inputs, Servovalve};
use servovalve_bench::frf::{self, sine_test, SineTestConfig};
use servovalve_size::size::{self, datasheet::Entries, Datasheet, SizeError};

const LPM: f64 = 60_000.0;

fn datasheet(name: &str) -> Datasheet {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tools/datasheets")
        .join(name);
    Entries::from_file(&path).unwrap().datasheet().unwrap()
}

#[allow(non_snake_case)]
fn rated_flow(p: &Parameters, p_T: f64, drop: f64) -> f64 {
    let mut v = Servovalve::new(*p).unwrap();
    let p_S = p_T + drop;
    v.set_inputs(Inputs {
        u_cmd: 10.0,
        p_S,
        p_T,
        p_A: p_S - drop / 2.0,
        p_B: p_T + drop / 2.0,
        ..Inputs::default()
    })
    .unwrap();
    v.initialize(0.0);
    for k in 1..=60 {
        v.advance_to(k as f64 * 1e-3).unwrap();
    }
    v.outputs().q_A
}

/// Runs with the ports re-blocked before every 1 ms step; returns the valve at the end.
#[allow(non_snake_case)]
fn blocked_run(
    p: &Parameters,
    u_cmd: f64,
    i_in: f64,
    p_S: f64,
    p_T: f64,
    t_end: f64,
) -> Servovalve {
    let mut v = Servovalve::new(*p).unwrap();
    let mid = 0.5 * (p_S + p_T);
    let mut u = Inputs {
        u_cmd,
        i_in,
        p_S,
        p_T,
        p_A: mid,
        p_B: mid,
        ..Inputs::default()
    };
    v.set_inputs(u).unwrap();
    v.initialize(0.0);
    let n = (t_end / 1e-3).round() as usize;
    for k in 1..=n {
        let l = blocked_port_leakage(p, v.outputs().x_s, p_S, p_T).unwrap();
        u.p_A = l.p_A;
        u.p_B = l.p_B;
        v.set_inputs(u).unwrap();
        v.advance_to(k as f64 * 1e-3).unwrap();
    }
    v
}

/// (f_90, damping) at 5 % stroke as tools/demo.py measures them.
fn small_signal(p: &Parameters, cfg: &SineTestConfig) -> (f64, f64) {
    let f = frf::log_space(20.0, 4000.0, 28);
    let r = frf::sweep(p, &[5.0], &f, cfg, &|_, _| {}).unwrap();
    let f90 = r[0].f_90.expect("a -90 deg crossing below 4 kHz");
    let (pt, _) = sine_test(p, 5.0, f90, cfg, false).unwrap();
    (f90, 0.5 / 10f64.powf(pt.gain_dB / 20.0))
}

fn within(name: &str, got: f64, fig: size::Figure) {
    let err = 100.0 * (got / fig.value - 1.0);
    eprintln!(
        "  {name}: {got:.4} for {} ({err:+.2} %, tolerance {} %)",
        fig.value, fig.tolerance_pct
    );
    assert!(
        err.abs() <= fig.tolerance_pct,
        "{name}: {got} is {err:+.2} % from {}, tolerance {} %",
        fig.value,
        fig.tolerance_pct
    );
}

#[allow(non_snake_case)]
fn sized_set_reproduces(name: &str) {
    let ds = datasheet(name);
    let s =
        size::size(&ds, &Parameters::default(), &|_| {}).unwrap_or_else(|e| panic!("{name}: {e}"));
    let p = s.params;
    let p_T = servovalve_data::defaults::tank_pressure_Pa();
    let p_S = p_T + ds.supply_pressure_bar * 1e5;
    eprintln!("{name} ({}):", ds.name);
    within(
        "rated flow (l/min)",
        LPM * rated_flow(&p, p_T, ds.valve_drop_bar * 1e5),
        ds.rated_flow_lpm,
    );
    let i = ds.rated_current_mA.value * 1e-3;
    let mut pc = p;
    pc.drive_mode = 1;
    let stroke = blocked_run(&pc, 0.0, i, p_S, p_T, 0.12).outputs().x_s_rel;
    within("rated current (mA)", 1e3 * i / stroke, ds.rated_current_mA);
    let leak = blocked_run(&p, 0.0, 0.0, p_S, p_T, 0.03).outputs().q_T;
    within("null leakage (l/min)", LPM * leak, ds.null_leakage_lpm);
    let (f90, zeta) = small_signal(&p, &SineTestConfig::new(p_S, p_T));
    within("f_90 (Hz)", f90, ds.f_90_Hz);
    within("damping", zeta, ds.damping);
    // The set is what the FMU would be given: it passes the model's own checks, and the
    // written parameter list carries every sized value.
    servovalve::params::check(&p).unwrap();
    let listed = s.parameter_values();
    for n in size::SIZED {
        assert!(
            listed.iter().any(|(k, _)| k == n),
            "{n} missing from the written set"
        );
    }
}

#[test]
fn the_d765_datasheet_is_reproduced() {
    sized_set_reproduces("d765.json");
}

#[test]
fn a_small_slow_valve_is_reproduced() {
    sized_set_reproduces("small-4lpm.json");
}

#[test]
fn a_larger_valve_on_140_bar_is_reproduced() {
    // 30 l/min needs more than the spool's circumference at the base stroke: the sizing
    // lengthens the stroke; the supply is not the base set's.
    sized_set_reproduces("large-140bar.json");
}

#[test]
fn a_100_lpm_valve_at_50_milliamps_is_reproduced() {
    // The stroke grows to 1.5 mm; the torque motor must be sized for it before the rated
    // flow is checked (it was checked with the base set's 80 mA limit and motor, issue 19).
    sized_set_reproduces("large-100lpm.json");
}

#[test]
fn the_current_limit_follows_the_rated_current_or_the_datasheet() {
    let mut d = datasheet("large-100lpm.json");
    d.rated_flow_lpm.value = 63.0;
    let s = size::size(&d, &Parameters::default(), &|_| {}).unwrap();
    assert_eq!(s.params.i_max, 0.1, "2 x 50 mA");
    d.current_limit_mA = Some(120.0);
    let s = size::size(&d, &Parameters::default(), &|_| {}).unwrap();
    assert_eq!(s.params.i_max, 0.12, "the datasheet's limit");
    // A limit below the rated current is refused before any sizing.
    let mut e = Entries::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/datasheets/large-100lpm.json"),
    )
    .unwrap();
    e.set_text("current_limit_mA", "40").unwrap();
    let err = e.datasheet().unwrap_err().to_string();
    assert!(
        err.contains("current_limit_mA = 40 must exceed rated_current_mA = 50"),
        "{err}"
    );
}

fn fails_naming(ds: &Datasheet, figure: &str, words: &str) {
    match size::size(ds, &Parameters::default(), &|_| {}) {
        Err(SizeError::Unreachable { figure: f, reason }) => {
            eprintln!("{f}: {reason}");
            assert_eq!(f, figure, "{reason}");
            assert!(reason.contains(words), "{reason}");
        }
        other => panic!("{figure}: expected an unreachable figure, got {other:?}"),
    }
}

#[test]
fn datasheets_that_cannot_be_met_fail_naming_the_figure() {
    let base = datasheet("d765.json");
    // Below the pilot stage's own flow at null.
    let mut d = base.clone();
    d.null_leakage_lpm = size::Figure {
        value: 0.3,
        tolerance_pct: 10.0,
    };
    fails_naming(&d, "null_leakage_lpm", "pilot stage");
    // Twice the flow with the stroke fixed: wider than the spool's circumference.
    let mut d = base.clone();
    d.rated_flow_lpm.value = 40.0;
    d.stroke_mm = Some(0.4);
    fails_naming(&d, "rated_flow_lpm", "circumference");
    // Three times the flow with a driver that gives only 41 mA for the rated 40 mA: the
    // flow forces hold the spool short of full stroke.
    let mut d = base.clone();
    d.rated_flow_lpm.value = 60.0;
    d.current_limit_mA = Some(41.0);
    fails_naming(&d, "rated_flow_lpm", "short");
    // The message names what to change.
    fails_naming(&d, "rated_flow_lpm", "current_limit_mA");
    fails_naming(&d, "rated_flow_lpm", "d_s");
    // Far beyond what this pilot stage can move the spool at.
    let mut d = base.clone();
    d.f_90_Hz.value = 3000.0;
    fails_naming(&d, "f_90_Hz", "out of reach");
}
