//! Prints the static catalogue figures of the default parameter set.
use servovalve::params::Parameters;
use servovalve::valve::{blocked_port_leakage, steady, Inputs, Servovalve};
fn main() {
    let p = Parameters::default();
    let v = Servovalve::new(p).unwrap();
    let mid = 36e5;
    let u = Inputs {
        p_S: 71e5,
        p_T: 1e5,
        p_A: mid,
        p_B: mid,
        ..Inputs::default()
    };
    let mut x = v.state().to_vec();
    x.resize(16, 0.0);
    x[4] = p.x_s_max;
    let e = v.assembly().evaluate(&u, &x);
    println!("rated flow {:.3} l/min", e.q_A * 60000.0);
    let l = blocked_port_leakage(&p, 0.0, 211e5, 1e5).unwrap();
    println!(
        "null leakage total {:.4} spool {:.4} pilot {:.4} l/min, p_A {:.2} bar p_B {:.2}",
        l.q_total * 6e4,
        l.q_spool * 6e4,
        l.q_pilot * 6e4,
        l.p_A / 1e5,
        l.p_B / 1e5
    );
    let (pl, pr, pe) = steady::pilot_at_rest(v.assembly(), 0.0, 211e5, 1e5);
    println!(
        "pilot p_L {:.3} bar p_R {:.3} p_E {:.3}, ratio {:.4}",
        pl / 1e5,
        pr / 1e5,
        pe / 1e5,
        pl / 211e5
    );
    println!("derived {:?}", v.derived());
}
