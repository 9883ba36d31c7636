//! The valve's part of a saved FMU state: the model's [`StateRecord`] and its byte form
//! (the whole state, [`crate::Snapshot`], is the store's over it). The store's common fields (mode, experiment, the importer's parameters, inputs and
//! pending input derivatives) and the header are [`fmi2::snapshot`]'s.
//!
//! Byte format: the header of [`fmi2::codec`] (magic `SVFMUST\0`, version 5, GUID, payload
//! length, FNV-1a checksum), the store's fields (see [`fmi2::snapshot`]: mode, dirty,
//! start, stop, tolerance, last successful time, parameters, inputs, pending input
//! derivatives), then the model record: t, x (u32 count and values), inputs, input
//! derivatives, the time the inputs hold at, parameters, energy_audit (u8), h_next, the
//! five solver counters (u64), then the coupling monitor: per port S, T, A, B its watch
//! ([`fmi2::snapshot::write_watch`]) and whether its pressure is out of range (u8).
//! Parameters and inputs are written by fmi2's helpers, in the generated XML order.
//!
//! Reading is as strict as setting through the API: every field of a (possibly forged)
//! record is validated: finite times in order, every parameter finite and in its declared
//! range and through the relation checks of `params::check`, every input finite and in its
//! declared range, finite states and a non-negative step size.
#![forbid(unsafe_code)]

use fmi2::codec::{Reader, Writer};
use fmi2::snapshot::{
    read_held, read_params, read_solver, read_watch, write_held, write_params, write_solver,
    write_watch,
};
use servovalve::params;
use servovalve::solver::N_MAX;
use servovalve::valve::monitor::{ValveMonitor, PORTS};
use servovalve::valve::StateRecord;
use servovalve::variables::Table;

pub const MAGIC: &[u8; 8] = b"SVFMUST\0";
/// Version 6: the coupling monitor's four port watches. Version 5: fourteen inputs (the supply and tank TLM ports' c and Zc added). Version 4:
/// ten inputs (the TLM load ports' c and Zc added). Version 3: the input
/// derivatives (pending ones, and the model's with their time). Version 2: inputs carry
/// their count (version 1 read them in a hand-written order).
pub const FORMAT_VERSION: u32 = 6;

/// The model record's payload.
pub fn write_record(r: &StateRecord, w: &mut Writer) {
    w.f64(r.t);
    w.u32(r.x.len() as u32);
    for v in r.x {
        w.f64(v);
    }
    write_held(w, &r.inputs);
    write_params(w, &r.parameters);
    w.bool(r.energy_audit);
    write_solver(w, &r.solver);
    for (p, out) in r.monitor.ports.iter().zip(r.monitor.out_of_range) {
        write_watch(w, p);
        w.bool(out);
    }
}

/// The model record, every field validated.
pub fn read_record(r: &mut Reader) -> Result<StateRecord, String> {
    let t = r.finite("t")?;
    let n = r.u32("state count")? as usize;
    if n != N_MAX {
        return Err(format!("{n} states stored, the model has {N_MAX}"));
    }
    let mut x = [0.0; N_MAX];
    for v in x.iter_mut() {
        *v = r.finite("state")?;
    }
    let inputs = read_held::<Table>(r, t)?;
    let parameters = read_params::<Table>(r)?;
    params::check(&parameters).map_err(|e| format!("model parameters: {e}"))?;
    let energy_audit = r.bool("energy_audit")?;
    let solver = read_solver(r)?;
    let mut monitor = ValveMonitor::default();
    for (k, name) in PORTS.iter().enumerate() {
        monitor.ports[k] = read_watch(r, name)?;
        monitor.out_of_range[k] = r.bool(&format!("monitor p_{name} out of range"))?;
    }
    Ok(StateRecord {
        t,
        x,
        inputs,
        parameters,
        energy_audit,
        solver,
        monitor,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{deserialize, serialize, Snapshot};
    use fmi2::{Experiment, State};
    use servovalve::params::Parameters;
    use servovalve::solver::SolverStats;
    use servovalve::valve::{HeldRecord, Inputs, SolverRecord};

    fn sample() -> Snapshot {
        let params = Parameters {
            drive_mode: 1,
            B_s: 1.25,
            ..Parameters::default()
        };
        let mut x = [0.0; N_MAX];
        x[3] = -1.0e-300;
        x[5] = f64::MIN_POSITIVE;
        // Every input different, so that any exchange of two in the codec shows.
        let inputs = Inputs {
            u_cmd: 1.5,
            i_in: 0.01,
            p_S: 200e5,
            p_T: 2e5,
            p_A: 90e5,
            p_B: 110e5,
            c_A: 95e5,
            Zc_A: 1e10,
            c_B: 105e5,
            Zc_B: 2e10,
            c_S: 205e5,
            Zc_S: 5e9,
            c_T: 1.5e5,
            Zc_T: 6e9,
        };
        let rec_inputs = Inputs {
            u_cmd: -2.5,
            i_in: -0.02,
            p_S: 190e5,
            p_T: 3e5,
            p_A: 80e5,
            p_B: 120e5,
            c_A: 85e5,
            Zc_A: 3e10,
            c_B: 115e5,
            Zc_B: 4e10,
            c_S: 195e5,
            Zc_S: 7e9,
            c_T: 2.5e5,
            Zc_T: 8e9,
        };
        Snapshot {
            mode: State::StepComplete,
            dirty: false,
            pending_du: Inputs {
                p_S: 1e6,
                ..Inputs::ZERO
            },
            params,
            inputs,
            experiment: Experiment {
                start: 0.1,
                stop: Some(2.0),
                tolerance: None,
            },
            last_successful_time: 0.3,
            model: StateRecord {
                t: 0.3,
                x,
                inputs: HeldRecord {
                    values: rec_inputs,
                    rates: Inputs {
                        u_cmd: 100.0,
                        p_A: -3e7,
                        ..Inputs::ZERO
                    },
                    t: 0.25,
                },
                parameters: params,
                energy_audit: true,
                solver: SolverRecord {
                    h_next: 1e-7,
                    stats: SolverStats {
                        steps: 1,
                        rejected: 2,
                        rhs_evals: 3,
                        jac_evals: 4,
                        lu_decomps: 5,
                    },
                },
                monitor: ValveMonitor {
                    ports: std::array::from_fn(|k| servovalve::valve::monitor::PortWatch {
                        p_last: 1e5 * (k + 1) as f64,
                        q_last: -1e-5 * k as f64,
                        filled: 3 + k as u32,
                        dp: std::array::from_fn(|j| (j + 10 * k) as f64 * 1e3 - 4e3),
                        dq: std::array::from_fn(|j| (j + k) as f64 * -1e-7),
                    }),
                    out_of_range: [false, true, false, true],
                },
            },
        }
    }

    #[test]
    fn round_trip_is_exact_field_by_field() {
        let s = sample();
        let back = deserialize(&serialize(&s)).unwrap();
        assert_eq!(back.inputs.named(), s.inputs.named());
        assert_eq!(
            back.model.inputs.values.named(),
            s.model.inputs.values.named()
        );
        assert_eq!(back, s);
    }

    #[test]
    fn every_corruption_is_refused() {
        let good = serialize(&sample());
        let mut bad = good.clone();
        let last = bad.len() - 1;
        bad[last] ^= 1;
        assert!(deserialize(&bad).unwrap_err().contains("checksum"));
        assert!(deserialize(&good[..good.len() - 3])
            .unwrap_err()
            .contains("truncated"));
        assert!(deserialize(&good[..10]).unwrap_err().contains("truncated"));
        let mut bad = good.clone();
        bad[8] = 9;
        assert!(deserialize(&bad).unwrap_err().contains("version"));
        let mut bad = good.clone();
        bad[17] ^= 0x20;
        assert!(deserialize(&bad).unwrap_err().contains("GUID"));
        assert!(deserialize(b"definitely not a state")
            .unwrap_err()
            .contains("magic"));
    }

    /// A forged state with a valid checksum: each non-physical field is refused by name.
    #[test]
    fn a_forged_state_with_a_valid_checksum_is_validated_field_by_field() {
        let forge = |f: &dyn Fn(&mut Snapshot)| {
            let mut s = sample();
            f(&mut s);
            deserialize(&serialize(&s)).unwrap_err()
        };
        let e = forge(&|s| s.params.B_f = f64::NAN);
        assert!(e.contains("B_f") && e.contains("not finite"), "{e}");
        let e = forge(&|s| s.model.parameters.drive_mode = 7);
        assert!(e.contains("drive_mode"), "{e}");
        let e = forge(&|s| s.model.t = f64::NAN);
        assert!(e.contains("t = NaN"), "{e}");
        let e = forge(&|s| s.experiment.start = f64::INFINITY);
        assert!(e.contains("start time"), "{e}");
        let e = forge(&|s| s.inputs.p_A = -1e308);
        assert!(e.contains("p_A") && e.contains("declared range"), "{e}");
        let e = forge(&|s| s.model.x[0] = f64::NAN);
        assert!(e.contains("state"), "{e}");
        let e = forge(&|s| s.model.solver.h_next = -1.0);
        assert!(e.contains("h_next"), "{e}");
        let e = forge(&|s| s.last_successful_time = 5.0);
        assert!(e.contains("out of order"), "{e}");
        let e = forge(&|s| s.mode = State::Error);
        assert!(e.contains("mode"), "{e}");
    }

    /// Issue 18, F4: forged states that no call sequence produces, each with a valid
    /// checksum, are refused by name.
    #[test]
    fn a_forged_state_no_call_sequence_produces_is_refused() {
        let forge = |f: &dyn Fn(&mut Snapshot)| {
            let mut s = sample();
            f(&mut s);
            deserialize(&serialize(&s)).unwrap_err()
        };
        // The store's and the record's copies of a fixed parameter differ.
        let e = forge(&|s| s.params.drive_mode = 0);
        assert!(
            e.contains("copies of the parameters differ") && e.contains("drive_mode"),
            "{e}"
        );
        // StepCanceled is never entered (DoStep never returns fmi2Pending).
        let e = forge(&|s| s.mode = State::StepCanceled);
        assert!(e.contains("StepCanceled"), "{e}");
        // The record's time far from the last successful time.
        let e = forge(&|s| s.model.t = 1e300);
        assert!(e.contains("out of order"), "{e}");
        // A model still to be built, after initialization.
        let e = forge(&|s| s.dirty = true);
        assert!(e.contains("dirty"), "{e}");
        // Held inputs timed before the state.
        let e = forge(&|s| s.model.inputs.rates = Inputs::ZERO);
        assert!(e.contains("t_inputs") && e.contains("held"), "{e}");
    }

    /// Issue 18, F3/F4: a state whose values are each finite but whose valve is not
    /// physical (the spool 1 m out, a pilot pressure of -1e9 Pa) is refused by
    /// fmi2SetFMUstate, naming it, and nothing changes.
    #[test]
    fn a_non_physical_valve_state_is_refused() {
        use fmi2::Slave;
        use servovalve::valve::layout::{P_L, X_S};
        let mut store = crate::instance::Instance::new(None).unwrap();
        store.exit_initialization().unwrap();
        let good = store.snapshot(State::StepComplete);
        assert!(store.restore(&good).is_ok());
        for (k, v, what) in [(X_S, 1.0, "x_s = 1e0 m"), (P_L, -1e9, "p_L = -1e9 Pa")] {
            let mut s = good.clone();
            s.model.x[k] = v;
            let s = deserialize(&serialize(&s)).unwrap();
            let e = store.restore(&s).unwrap_err().0;
            assert!(e.contains("non-physical") && e.contains(what), "{e}");
            assert_eq!(store.snapshot(State::StepComplete), good, "nothing changed");
        }
    }

    /// Issue 18, F1: before initialization, after fmi2SetupExperiment(startTime = 0.5), the
    /// model is still the one built at t = 0 (to be rebuilt at the start time): such a
    /// state round-trips, and the store accepts it as fmi2SetFMUstate does.
    #[test]
    fn a_state_saved_after_setup_experiment_and_before_initialization_round_trips() {
        use fmi2::Slave;
        let mut store = crate::instance::Instance::new(None).unwrap();
        store
            .setup_experiment(Experiment {
                start: 0.5,
                stop: None,
                tolerance: None,
            })
            .unwrap();
        for mode in [State::Instantiated, State::InitializationMode] {
            let s = store.snapshot(mode);
            assert_eq!(
                (s.model.t, s.last_successful_time, s.dirty),
                (0.0, 0.5, true)
            );
            let back = deserialize(&serialize(&s)).unwrap();
            assert_eq!(back, s);
            let mut other = crate::instance::Instance::new(None).unwrap();
            assert_eq!(other.restore(&back).unwrap(), mode);
        }
        // The same state with the model built and not at the start: refused both ways.
        let mut s = store.snapshot(State::InitializationMode);
        s.dirty = false;
        let e = deserialize(&serialize(&s)).unwrap_err();
        assert!(e.contains("out of order"), "{e}");
        let e = store.restore(&s).unwrap_err().0;
        assert!(e.contains("out of order"), "{e}");
    }
}
