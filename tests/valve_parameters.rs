//! Changing parameters of a running valve: a change that adds or removes states is refused
//! with the parameters that cause it named (it used to be reported as `m_f` whatever the
//! cause).

use servovalve::params::Parameters;
use servovalve::valve::Servovalve;

#[test]
fn a_structure_change_names_the_parameters_that_switch_states() {
    let mut v = Servovalve::new(Parameters::default()).unwrap();
    for (name, set) in [
        (
            "L_c",
            (|p: &mut Parameters| p.L_c = 5e-3) as fn(&mut Parameters),
        ),
        ("tau_m", |p| p.tau_m = 1e-4),
        ("w_h", |p| p.w_h = 1e-3),
        ("tau_d", |p| p.tau_d = 1e-4),
        ("f_sensor", |p| p.f_sensor = 2000.0),
        ("m_f", |p| p.m_f = 1e-4),
    ] {
        let mut p = Parameters::default();
        set(&mut p);
        let e = v.set_parameters(p).unwrap_err().to_string();
        assert!(
            e.contains(name) && e.contains("new instance"),
            "{name}: {e}"
        );
        if name != "m_f" {
            assert!(!e.contains("m_f"), "{name} blamed on m_f: {e}");
        }
    }
    // A change that keeps the structure is accepted.
    let p = Parameters {
        B_s: 1.1 * Parameters::default().B_s,
        ..Parameters::default()
    };
    v.set_parameters(p).unwrap();
}
