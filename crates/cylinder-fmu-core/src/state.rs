//! The cylinder's part of a saved FMU state: the model's [`StateRecord`] and the coupling
//! monitor, and their byte form. The store's common fields (mode, experiment, the
//! importer's parameters and inputs) and the header are [`fmi2::snapshot`]'s.
//!
//! Byte format: the codec's header (magic `CYFMUST\0`, version 2, GUID, payload length,
//! FNV-1a checksum), the store's fields (see [`fmi2::snapshot`]: mode, dirty, start,
//! stop, tolerance, last successful time, parameters, inputs, the input derivatives set
//! before the end of initialization), then the model record: t, x (u32 count and
//! values), inputs, input derivatives (u32 count and values, XML order), the inputs' time
//! t_inputs (f64), parameters, h_next, the five solver counters (u64),
//! then the coupling monitor: per chamber A, B the last pressure and inflow (f64), the
//! steps seen (u32), the last pressure and inflow changes (2 x 2 WINDOW f64).
//! Version 1 (before input interpolation) had neither the derivatives nor t_inputs, in
//! either part; its states are refused by version, not misread.
//!
//! Reading is as strict as setting through the API: every field of a (possibly forged)
//! record is validated: finite values, every parameter finite and in its declared range
//! and through `params::check`, every input finite and in its declared range, every input
//! derivative finite, t_inputs finite, not after t and equal to t when the inputs are
//! held (as every saved state has it), a non-negative step size, the monitor's counts in
//! range. (The store then refuses a state
//! that is non-physical as a whole.)
#![forbid(unsafe_code)]

use cylinder::equations::N;
use cylinder::monitor::CouplingMonitor;
use cylinder::params;
use cylinder::variables::Table;
use cylinder::StateRecord;
use fmi2::codec::{Reader, Writer};
use fmi2::snapshot::{
    read_held, read_params, read_solver, read_watch, write_held, write_params, write_solver,
    write_watch,
};

pub const MAGIC: &[u8; 8] = b"CYFMUST\0";
pub const FORMAT_VERSION: u32 = 2;

/// What the cylinder FMU saves besides the store's fields.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub model: StateRecord,
    pub monitor: CouplingMonitor,
}

/// The record's payload.
pub fn write_record(rec: &Record, w: &mut Writer) {
    let r = &rec.model;
    w.f64(r.t);
    w.u32(r.x.len() as u32);
    for v in r.x {
        w.f64(v);
    }
    write_held(w, &r.inputs);
    write_params(w, &r.parameters);
    write_solver(w, &r.solver);
    for p in &rec.monitor.ports {
        write_watch(w, p);
    }
}

/// The record, every field validated.
pub fn read_record(r: &mut Reader) -> Result<Record, String> {
    let t = r.finite("t")?;
    let n = r.u32("state count")? as usize;
    if n != N {
        return Err(format!("{n} states stored, the model has {N}"));
    }
    let mut x = [0.0; N];
    for (v, name) in x.iter_mut().zip(["x_p", "v_p", "p_A", "p_B"]) {
        *v = r.finite(name)?;
    }
    let inputs = read_held::<Table>(r, t)?;
    let parameters = read_params::<Table>(r)?;
    params::check(&parameters).map_err(|e| format!("model parameters: {e}"))?;
    let solver = read_solver(r)?;
    let mut monitor = CouplingMonitor::default();
    for (w, name) in monitor.ports.iter_mut().zip(["A", "B"]) {
        *w = read_watch(r, name)?;
    }
    Ok(Record {
        model: StateRecord {
            t,
            x,
            inputs,
            parameters,
            solver,
        },
        monitor,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{deserialize, serialize, Snapshot};
    use cylinder::params::Parameters;
    use cylinder::{HeldRecord, Inputs, SolverRecord, SolverStats};
    use fmi2::{Experiment, State};

    fn sample() -> Snapshot {
        let params = Parameters {
            port_mode: 1,
            B_v: 1234.5,
            ..Parameters::default()
        };
        // Every input different, so that any exchange of two in the codec shows.
        let inputs = Inputs {
            q_A: 1e-4,
            q_B: -2e-4,
            c_A: 80e5,
            Zc_A: 3e9,
            c_B: 40e5,
            Zc_B: 4e9,
            F_L: 1500.0,
        };
        let rec_inputs = Inputs {
            q_A: -3e-4,
            q_B: 5e-4,
            c_A: 70e5,
            Zc_A: 6e9,
            c_B: 30e5,
            Zc_B: 7e9,
            F_L: -800.0,
        };
        Snapshot {
            mode: State::StepComplete,
            dirty: false,
            pending_du: Inputs {
                q_B: 0.25,
                c_A: -1e7,
                ..Inputs::ZERO
            },
            params,
            inputs,
            experiment: Experiment {
                start: 0.1,
                stop: Some(2.0),
                tolerance: Some(1e-7),
            },
            last_successful_time: 0.3,
            model: Record {
                model: StateRecord {
                    t: 0.3,
                    x: [0.12, -1e-300, 51e5, 49e5],
                    inputs: HeldRecord {
                        values: rec_inputs,
                        rates: Inputs {
                            q_A: 1e-3,
                            q_B: -2e-3,
                            c_A: 3e8,
                            Zc_A: -4e9,
                            c_B: 5e8,
                            Zc_B: 6e9,
                            F_L: -7e4,
                        },
                        t: 0.25,
                    },
                    parameters: params,
                    solver: SolverRecord {
                        h_next: 1e-5,
                        stats: SolverStats {
                            steps: 1,
                            rejected: 2,
                            rhs_evals: 3,
                            jac_evals: 4,
                            lu_decomps: 5,
                        },
                    },
                },
                monitor: cylinder::monitor::CouplingMonitor {
                    ports: [
                        cylinder::monitor::PortWatch {
                            p_last: 51e5,
                            q_last: 1e-5,
                            filled: 9,
                            dp: std::array::from_fn(|k| k as f64 * 1e3 - 4e3),
                            dq: std::array::from_fn(|k| k as f64 * -1e-7),
                        },
                        cylinder::monitor::PortWatch {
                            p_last: 49e5,
                            q_last: -2e-5,
                            filled: 16,
                            dp: std::array::from_fn(|k| (k as f64).sin()),
                            dq: std::array::from_fn(|k| (k as f64).cos() * 1e-6),
                        },
                    ],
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
            back.model.model.inputs.values.named(),
            s.model.model.inputs.values.named()
        );
        assert_eq!(
            back.model.model.inputs.rates.named(),
            s.model.model.inputs.rates.named()
        );
        assert_eq!(back.pending_du.named(), s.pending_du.named());
        assert_eq!(
            back.model.model.inputs.t.to_bits(),
            s.model.model.inputs.t.to_bits()
        );
        assert_eq!(
            back.model.model.x.map(f64::to_bits),
            s.model.model.x.map(f64::to_bits)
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
        let mut bad = good.clone();
        bad[8] = 9;
        assert!(deserialize(&bad).unwrap_err().contains("version"));
        let mut bad = good.clone();
        bad[17] ^= 0x20;
        assert!(deserialize(&bad).unwrap_err().contains("GUID"));
        assert!(deserialize(b"SVFMUST\0 a servovalve state")
            .unwrap_err()
            .contains("magic"));
    }

    /// A forged state with a valid checksum: each bad field is refused by name.
    #[test]
    fn a_forged_state_with_a_valid_checksum_is_validated_field_by_field() {
        let forge = |f: &dyn Fn(&mut Snapshot)| {
            let mut s = sample();
            f(&mut s);
            deserialize(&serialize(&s)).unwrap_err()
        };
        let e = forge(&|s| s.params.beta = f64::NAN);
        assert!(e.contains("beta") && e.contains("not finite"), "{e}");
        let e = forge(&|s| s.model.model.parameters.port_mode = 3);
        assert!(e.contains("port_mode"), "{e}");
        let e = forge(&|s| s.model.model.parameters.d_r = 0.05);
        assert!(e.contains("d_r, d_p"), "{e}");
        let e = forge(&|s| s.model.model.t = f64::NAN);
        assert!(e.contains("t = NaN"), "{e}");
        let e = forge(&|s| s.model.model.x[2] = f64::INFINITY);
        assert!(e.contains("p_A = inf"), "{e}");
        let e = forge(&|s| s.inputs.Zc_A = 0.0);
        assert!(e.contains("Zc_A") && e.contains("declared range"), "{e}");
        let e = forge(&|s| s.model.model.inputs.values.q_B = 1e9);
        assert!(e.contains("q_B"), "{e}");
        let e = forge(&|s| s.model.model.inputs.rates.Zc_B = f64::NAN);
        assert!(e.contains("dZc_B/dt") && e.contains("not finite"), "{e}");
        let e = forge(&|s| s.pending_du.F_L = f64::INFINITY);
        assert!(e.contains("dF_L/dt") && e.contains("not finite"), "{e}");
        let e = forge(&|s| s.model.model.inputs.t = f64::NAN);
        assert!(e.contains("t_inputs = NaN"), "{e}");
        let e = forge(&|s| s.model.model.inputs.t = 0.31);
        assert!(e.contains("t_inputs") && e.contains("after"), "{e}");
        let e = forge(&|s| s.model.model.inputs.rates = Inputs::ZERO);
        assert!(e.contains("t_inputs") && e.contains("held"), "{e}");
        let e = forge(&|s| s.model.model.solver.h_next = -1.0);
        assert!(e.contains("h_next"), "{e}");
        let e = forge(&|s| s.last_successful_time = 5.0);
        assert!(e.contains("out of order"), "{e}");
        let e = forge(&|s| s.mode = State::Fatal);
        assert!(e.contains("mode"), "{e}");
        let e = forge(&|s| s.model.monitor.ports[1].dp[3] = f64::NAN);
        assert!(e.contains("monitor dp_B"), "{e}");
        let e = forge(&|s| s.model.monitor.ports[0].filled = 17);
        assert!(e.contains("monitor steps A"), "{e}");
        let e = forge(&|s| s.experiment.tolerance = Some(-1.0));
        assert!(e.contains("tolerance"), "{e}");
    }
}
