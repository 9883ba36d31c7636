//! Prints the blocked-port leakage curve of the default parameters near null.
use servovalve::params::Parameters;
use servovalve::valve::blocked_port_leakage;
fn main() {
    let p = Parameters::default();
    for k in 0..=40 {
        let xs = k as f64 * 0.25e-6;
        let l = blocked_port_leakage(&p, xs, 211e5, 1e5).unwrap();
        println!(
            "{:6.2} um  spool {:.4}  total {:.4} l/min  p_A {:.1} bar",
            xs * 1e6,
            l.q_spool * 6e4,
            l.q_total * 6e4,
            l.p_A / 1e5
        );
    }
}
