//! The frequency-response estimators recover a known linear system's response.
//!
//! The system is the 2nd-order low-pass H(s) = w0^2 / (s^2 + 2 zeta w0 s + w0^2)
//! (f0 = 120 Hz, zeta = 0.3). Its steady-state output to a sum of sines is exact
//! (|H| and arg H at each frequency), so the estimators are checked against the truth, with
//! measurement noise added, to a stated tolerance.

use std::f64::consts::PI;

use servovalve_bench::frf::{bandwidth, log_space};
use servovalve_bench::rng::Rng;
use servovalve_bench::signal::{
    first_crossing, h1_at_frequency, h1_estimate, sine_fit, sine_response, Complex,
};
use servovalve_data::data::BodePoint;

const F0: f64 = 120.0;
const ZETA: f64 = 0.3;

fn h(f: f64) -> Complex {
    let w0 = 2.0 * PI * F0;
    let w = 2.0 * PI * f;
    Complex::new(w0 * w0, 0.0).div(Complex::new(w0 * w0 - w * w, 2.0 * ZETA * w0 * w))
}

/// Exact steady-state output of H to sum_k a_k sin(w_k t + p_k).
fn respond(t: &[f64], comps: &[(f64, f64, f64)]) -> (Vec<f64>, Vec<f64>) {
    let u = t
        .iter()
        .map(|&t| {
            comps
                .iter()
                .map(|&(a, f, p)| a * (2.0 * PI * f * t + p).sin())
                .sum()
        })
        .collect();
    let y = t
        .iter()
        .map(|&t| {
            comps
                .iter()
                .map(|&(a, f, p)| a * h(f).abs() * (2.0 * PI * f * t + p + h(f).arg()).sin())
                .sum()
        })
        .collect();
    (u, y)
}

#[test]
fn sine_fit_recovers_gain_and_phase_of_a_second_order_system() {
    let mut rng = Rng::new(7);
    for f in [5.0, 60.0, 120.0, 300.0, 900.0] {
        let fs = 200.0 * f;
        let n = (10.0 * fs / f) as usize; // 10 whole periods
        let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
        let (u, mut y) = respond(&t, &[(1.0, f, 0.4)]);
        y.iter_mut()
            .for_each(|v| *v += 0.01 * h(f).abs() * rng.normal());
        let est = sine_response(&t, &u, &y, f).unwrap();
        let (dg, dp) = (est.db() - h(f).db(), (est.arg() - h(f).arg()).to_degrees());
        assert!(
            dg.abs() < 0.02 && dp.abs() < 0.2,
            "f = {f} Hz: gain error {dg} dB, phase error {dp} deg"
        );
    }
    // The fit's own amplitude, phase and offset.
    let t: Vec<f64> = (0..1000).map(|k| k as f64 * 1e-4).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|&t| 0.3 + 2.0 * (2.0 * PI * 50.0 * t - 0.7).sin())
        .collect();
    let fit = sine_fit(&t, &y, 50.0).unwrap();
    assert!(
        (fit.amplitude - 2.0).abs() < 1e-9
            && (fit.phase + 0.7).abs() < 1e-9
            && (fit.offset - 0.3).abs() < 1e-9,
        "{fit:?}"
    );
}

#[test]
fn h1_recovers_a_second_order_system_from_a_noisy_multisine() {
    let (fs, nper) = (8192.0, 1024usize);
    let df = fs / nper as f64; // 8 Hz bins
    let bins: Vec<usize> = vec![1, 2, 4, 8, 12, 15, 18, 25, 40, 60, 90];
    let mut rng = Rng::new(3);
    let comps: Vec<(f64, f64, f64)> = bins
        .iter()
        .map(|&k| (1.0, k as f64 * df, 2.0 * PI * rng.uniform()))
        .collect();
    let n = 16 * nper;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
    let (u, mut y) = respond(&t, &comps);
    y.iter_mut().for_each(|v| *v += 0.003 * rng.normal());
    let est = h1_estimate(&u, &y, fs, nper).unwrap();
    assert_eq!(est.segments, 31);
    for &k in &bins {
        let f = k as f64 * df;
        assert!((est.frequency_hz[k] - f).abs() < 1e-9);
        let (dg, dp) = (
            est.h[k].db() - h(f).db(),
            (est.h[k].arg() - h(f).arg()).to_degrees(),
        );
        assert!(
            dg.abs() < 0.1 && dp.abs() < 1.0,
            "f = {f} Hz: gain error {dg} dB, phase error {dp} deg"
        );
        assert!(
            est.coherence[k] > 0.99,
            "coherence {} at {f} Hz",
            est.coherence[k]
        );
    }
    // A bin with no excitation carries only noise: low coherence.
    assert!(
        est.coherence[30] < 0.5,
        "coherence {} at an unexcited bin",
        est.coherence[30]
    );
}

#[test]
fn sine_fit_and_h1_agree_on_the_same_stepped_sine() {
    let (fs, nper) = (4096.0, 512usize);
    let f = 24.0 * fs / nper as f64; // on a bin: 192 Hz, above the resonance
    let t: Vec<f64> = (0..8 * nper).map(|k| k as f64 / fs).collect();
    let mut rng = Rng::new(11);
    let (u, mut y) = respond(&t, &[(1.0, f, 0.0)]);
    y.iter_mut().for_each(|v| *v += 0.005 * rng.normal());
    let sf = sine_response(&t, &u, &y, f).unwrap();
    let e = h1_estimate(&u, &y, fs, nper).unwrap();
    let hk = e.h[24];
    assert!(
        (sf.db() - hk.db()).abs() < 0.05,
        "sine fit {} dB, H1 {} dB",
        sf.db(),
        hk.db()
    );
    assert!(
        (sf.arg() - hk.arg()).to_degrees().abs() < 0.5,
        "sine fit {} rad, H1 {} rad",
        sf.arg(),
        hk.arg()
    );
}

#[test]
fn a_tiny_integrator_run_gives_the_same_response_as_the_formula() {
    // RK4 on x'' = w0^2 (u - x) - 2 zeta w0 x', the transient discarded, fit over whole periods.
    let w0 = 2.0 * PI * F0;
    for f in [30.0, 150.0] {
        let hstep = 1.0 / (f * 400.0);
        let u = |t: f64| (2.0 * PI * f * t).sin();
        let rhs = |t: f64, s: [f64; 2]| [s[1], w0 * w0 * (u(t) - s[0]) - 2.0 * ZETA * w0 * s[1]];
        let mut s = [0.0, 0.0];
        let (mut ts, mut us, mut ys) = (vec![], vec![], vec![]);
        for k in 0..(400 * 40) {
            let t = k as f64 * hstep;
            if k >= 400 * 30 {
                ts.push(t);
                us.push(u(t));
                ys.push(s[0]);
            }
            let k1 = rhs(t, s);
            let k2 = rhs(
                t + hstep / 2.0,
                [s[0] + hstep / 2.0 * k1[0], s[1] + hstep / 2.0 * k1[1]],
            );
            let k3 = rhs(
                t + hstep / 2.0,
                [s[0] + hstep / 2.0 * k2[0], s[1] + hstep / 2.0 * k2[1]],
            );
            let k4 = rhs(t + hstep, [s[0] + hstep * k3[0], s[1] + hstep * k3[1]]);
            for i in 0..2 {
                s[i] += hstep / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        let est = sine_response(&ts, &us, &ys, f).unwrap();
        assert!(
            (est.db() - h(f).db()).abs() < 0.01,
            "f = {f}: {} dB vs {} dB",
            est.db(),
            h(f).db()
        );
        assert!(
            (est.arg() - h(f).arg()).to_degrees().abs() < 0.1,
            "f = {f}: phase {} vs {}",
            est.arg(),
            h(f).arg()
        );
    }
}

#[test]
fn bandwidth_figures_are_interpolated_crossings() {
    // First-order lag with corner fc = 200 Hz: -3 dB at fc sqrt(10^0.3 - 1) = 0.99763 fc.
    // The 2nd-order system reaches -90 deg exactly at f0.
    let fc = 200.0;
    let pts: Vec<BodePoint> = log_space(1.0, 2000.0, 60)
        .into_iter()
        .map(|f| {
            let hf = Complex::new(1.0, 0.0).div(Complex::new(1.0, f / fc));
            BodePoint {
                frequency_Hz: f,
                gain_dB: hf.db(),
                phase_deg: hf.arg().to_degrees(),
            }
        })
        .collect();
    let (f3, f90_first_order) = bandwidth(&pts);
    let f3 = f3.unwrap();
    assert!((f3 / (fc * 0.99763)).ln().abs() < 0.01, "f_-3dB = {f3} Hz");
    assert_eq!(
        f90_first_order, None,
        "a first-order lag never reaches -90 deg"
    );
    let f: Vec<f64> = pts.iter().map(|p| p.frequency_Hz).collect();
    let ph2: Vec<f64> = f.iter().map(|&f| h(f).arg().to_degrees()).collect();
    let f90 = first_crossing(&f, &ph2, -90.0).unwrap();
    assert!((f90 / F0).ln().abs() < 0.01, "f_-90 = {f90} Hz");
    assert_eq!(first_crossing(&f, &ph2, -200.0), None);
}

#[test]
fn the_sine_test_records_the_position_through_the_sensor_as_a_bench_does() {
    // With the sensor filter on, what the test reports is x_s_meas: its ratio to the true
    // x_s is the filter of effects.md, H = w_n^2 / (w_n^2 - w^2 + 2 j zeta w_n w), whatever
    // the loop does to x_s itself.
    use servovalve::params::Parameters;
    use servovalve_bench::frf::{sine_test, step_for, SineTestConfig};
    let p = Parameters {
        f_sensor: 800.0,
        ..Default::default()
    };
    let cfg = SineTestConfig::default();
    for f in [100.0, 400.0] {
        let (pt, rec) = sine_test(&p, 10.0, f, &cfg, true).unwrap();
        let rec = rec.unwrap();
        let (n_per, _) = step_for(f);
        let start = rec.t.len() - 2 * n_per;
        let t = &rec.t[start..];
        let meas = sine_response(t, &rec.x_s[start..], &rec.x_s_meas[start..], f).unwrap();
        let (wn, w, z) = (2.0 * PI * p.f_sensor, 2.0 * PI * f, p.zeta_sensor);
        let den = Complex::new(wn * wn - w * w, 2.0 * z * wn * w);
        let filter = Complex::new(wn * wn, 0.0).div(den);
        assert!(
            (meas.db() - filter.db()).abs() < 0.05,
            "{f} Hz: {} dB vs {} dB",
            meas.db(),
            filter.db()
        );
        assert!(
            (meas.arg() - filter.arg()).to_degrees().abs() < 0.5,
            "{f} Hz: {} deg vs {} deg",
            meas.arg().to_degrees(),
            filter.arg().to_degrees()
        );
        // The reported point is the recorded (measured) position over the reference.
        let x_ref: Vec<f64> = rec.u_cmd.iter().map(|u| p.x_s_max * u / 10.0).collect();
        let rep = sine_response(t, &x_ref[start..], &rec.x_s_meas[start..], f).unwrap();
        assert!(
            (rep.db() - pt.gain_dB).abs() < 0.05
                && (rep.arg().to_degrees() - pt.phase_deg).abs() < 0.5
        );
    }
}

#[test]
fn model_sine_test_is_consistent_with_its_own_recording_and_tracks_at_low_frequency() {
    use servovalve::params::Parameters;
    use servovalve_bench::frf::{sine_test, step_for, sweep, SineTestConfig};
    let p = Parameters::default();
    let cfg = SineTestConfig::default();
    let (pt, rec) = sine_test(&p, 40.0, 200.0, &cfg, true).unwrap();
    let rec = rec.unwrap();
    let (n_per, _) = step_for(200.0);
    let start = rec.t.len() - 4 * n_per; // the last 4 whole periods (the fit window)
    let x_ref: Vec<f64> = rec.u_cmd.iter().map(|u| p.x_s_max * u / 10.0).collect();
    let est = sine_response(&rec.t[start..], &x_ref[start..], &rec.x_s[start..], 200.0).unwrap();
    assert!(
        (est.db() - pt.gain_dB).abs() < 0.05,
        "{} dB vs {} dB",
        est.db(),
        pt.gain_dB
    );
    assert!(
        (est.arg().to_degrees() - pt.phase_deg).abs() < 0.5,
        "{} deg vs {} deg",
        est.arg().to_degrees(),
        pt.phase_deg
    );
    let r = sweep(&p, &[40.0], &[2.0, 20.0], &cfg, &|_, _| {})
        .map_err(|e| format!("{e:?}"))
        .unwrap();
    let lo = r[0].points[0];
    assert!(
        lo.gain_dB.abs() < 0.2 && lo.phase_deg.abs() < 3.0,
        "the PI loop tracks at 2 Hz: {lo:?}"
    );
    assert!(
        r[0].points[1].phase_deg < lo.phase_deg,
        "more lag at 20 Hz than at 2 Hz"
    );
}

#[test]
fn h1_at_the_test_frequency_recovers_a_stepped_sine_and_its_coherence_means_something() {
    let mut rng = Rng::new(11);
    for f in [10.0, 120.0, 400.0] {
        let fs = 200.0 * f;
        let n = (40.0 * fs / f) as usize + 37; // 40 periods and a ragged end
        let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
        let (u, mut y) = respond(&t, &[(1.0, f, 0.2)]);
        y.iter_mut()
            .for_each(|v| *v += 0.05 * h(f).abs() * rng.normal());
        let e = h1_at_frequency(&u, &y, fs, f, 8).unwrap();
        let (dg, dp) = (e.h.db() - h(f).db(), (e.h.arg() - h(f).arg()).to_degrees());
        assert!(
            dg.abs() < 0.05 && dp.abs() < 0.5,
            "f = {f} Hz: gain error {dg} dB, phase error {dp} deg"
        );
        assert!(
            e.coherence > 0.99 && e.coherence < 1.0,
            "coherence {} with 5 % noise",
            e.coherence
        );
        assert_eq!(e.segments, 8);
        // Agrees with the sine fit on the same record.
        let sf = sine_response(
            &t[..(40.0 * fs / f) as usize],
            &u[..(40.0 * fs / f) as usize],
            &y[..(40.0 * fs / f) as usize],
            f,
        )
        .unwrap();
        assert!(
            (sf.db() - e.h.db()).abs() < 0.05 && (sf.arg() - e.h.arg()).to_degrees().abs() < 0.5
        );
    }
    // Two unrelated signals: the coherence is low, not 1 (with one segment it would be 1).
    let fs = 2000.0;
    let u: Vec<f64> = (0..4000)
        .map(|k| (2.0 * PI * 20.0 * k as f64 / fs).sin())
        .collect();
    let y: Vec<f64> = (0..4000).map(|_| rng.normal()).collect();
    let e = h1_at_frequency(&u, &y, fs, 20.0, 8).unwrap();
    assert!(
        e.coherence < 0.5,
        "coherence of noise against a sine: {}",
        e.coherence
    );
    // Too few periods or segments is refused.
    assert!(h1_at_frequency(&u[..300], &y[..300], fs, 20.0, 8).is_err());
    assert!(h1_at_frequency(&u, &y, fs, 20.0, 1).is_err());
}

#[test]
fn crossings_at_the_edges_of_the_band() {
    let f = [10.0, 100.0, 1000.0];
    // Already below at the first frequency: the crossing is at or below it (not a later one).
    assert_eq!(first_crossing(&f, &[-4.0, -2.0, -6.0], -3.0), Some(10.0));
    // Exactly at the level at a tested point.
    assert_eq!(first_crossing(&f, &[-1.0, -3.0, -6.0], -3.0), Some(100.0));
    // Never reached: above the band.
    assert_eq!(first_crossing(&f, &[-1.0, -2.0, -2.5], -3.0), None);
    // A regular crossing, interpolated in log frequency: -3 dB halfway from -2 to -4.
    let x = first_crossing(&f, &[-1.0, -2.0, -4.0], -3.0).unwrap();
    assert!((x - 316.227766).abs() < 1e-3, "{x}");
}
