//! The supply's part of a saved FMU state: the model's [`StateRecord`] and its byte form.
//! The store's common fields (mode, experiment, the importer's parameters and inputs) and
//! the header are [`fmi2::snapshot`]'s, and so are the codecs of the co-simulation core's
//! records in it (the held input, the solver record), the same as every FMU's.
//!
//! Byte format: the codec's header (magic `SPFMUST\0`, version 3, GUID, payload length,
//! FNV-1a checksum), the store's fields, then the model record: t, x (u32 count and the
//! values p_P, q_l, p_S), the held input (`fmi2::snapshot::write_held`: the input, its
//! rate, always zero, and the input's time t_inputs, equal to t), parameters, h_next and
//! the five solver counters (u64; `fmi2::snapshot::write_solver`). Version 1 (before the
//! shared core) had neither the rate nor t_inputs; its states are refused by version, not
//! misread; version 2 (before the TLM port) had neither the inputs c_S, Zc_S nor the
//! parameter port_mode, and is refused by version too.
//!
//! Every field of a (possibly forged) record is validated as strictly as a value set
//! through the API: a rate that is not zero (the supply holds its input) or a t_inputs
//! other than t is refused by name (the store then refuses a state that is non-physical as
//! a whole).
#![forbid(unsafe_code)]

use fmi2::codec::{Reader, Writer};
use fmi2::snapshot::{read_held, read_params, read_solver, write_held, write_params, write_solver};
use hydraulic_supply::equations::N;
use hydraulic_supply::params;
use hydraulic_supply::variables::Table;
use hydraulic_supply::StateRecord;

pub const MAGIC: &[u8; 8] = b"SPFMUST\0";
pub const FORMAT_VERSION: u32 = 3;

/// The record's payload.
pub fn write_record(r: &StateRecord, w: &mut Writer) {
    w.f64(r.t);
    w.u32(r.x.len() as u32);
    for v in r.x {
        w.f64(v);
    }
    write_held(w, &r.inputs);
    write_params(w, &r.parameters);
    write_solver(w, &r.solver);
}

/// The record, every field validated.
pub fn read_record(r: &mut Reader) -> Result<StateRecord, String> {
    let t = r.finite("t")?;
    let n = r.u32("state count")? as usize;
    if n != N {
        return Err(format!("{n} states stored, the model has {N}"));
    }
    let mut x = [0.0; N];
    for (v, name) in x.iter_mut().zip(["p_P", "q_l", "p_S"]) {
        *v = r.finite(name)?;
    }
    let inputs = read_held::<Table>(r, t)?;
    let parameters = read_params::<Table>(r)?;
    params::check(&parameters).map_err(|e| format!("model parameters: {e}"))?;
    let solver = read_solver(r)?;
    Ok(StateRecord {
        t,
        x,
        inputs,
        parameters,
        solver,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{deserialize, serialize, Snapshot};
    use fmi2::{Experiment, State};
    use hydraulic_supply::{HeldRecord, Inputs, Parameters, SolverRecord, SolverStats};

    fn sample() -> Snapshot {
        let params = Parameters {
            R_f: 3e8,
            ..Parameters::default()
        };
        Snapshot {
            mode: State::StepComplete,
            dirty: false,
            pending_du: Inputs::ZERO,
            params,
            inputs: Inputs {
                q_S: 1e-4,
                ..Inputs::default()
            },
            experiment: Experiment {
                start: 0.1,
                stop: Some(2.0),
                tolerance: Some(1e-7),
            },
            last_successful_time: 0.3,
            model: StateRecord {
                t: 0.3,
                x: [205e5, 2e-4, -1e-300],
                inputs: HeldRecord {
                    values: Inputs {
                        q_S: -3e-5,
                        ..Inputs::default()
                    },
                    rates: Inputs::ZERO,
                    t: 0.3,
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
        }
    }

    #[test]
    fn round_trip_is_exact_field_by_field() {
        let s = sample();
        let back = deserialize(&serialize(&s)).unwrap();
        assert_eq!(back.model.x.map(f64::to_bits), s.model.x.map(f64::to_bits));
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
        assert!(deserialize(b"CYFMUST\0 a cylinder state")
            .unwrap_err()
            .contains("magic"));
        // A state of the format before the shared core (version 1) is refused by its
        // version, not misread.
        for v in [1u32, 2] {
            let mut old = good.clone();
            old[8..12].copy_from_slice(&v.to_le_bytes());
            let e = deserialize(&old).unwrap_err();
            assert!(
                e.contains(&format!("version {v}")) && e.contains("3"),
                "{e}"
            );
        }
    }

    #[test]
    fn a_forged_state_with_a_valid_checksum_is_validated_field_by_field() {
        let forge = |f: &dyn Fn(&mut Snapshot)| {
            let mut s = sample();
            f(&mut s);
            deserialize(&serialize(&s)).unwrap_err()
        };
        let e = forge(&|s| s.params.beta = f64::NAN);
        assert!(e.contains("beta") && e.contains("not finite"), "{e}");
        let e = forge(&|s| s.model.parameters.p_cr = 0.5e5);
        assert!(e.contains("p_cr"), "{e}");
        let e = forge(&|s| s.model.x[2] = f64::INFINITY);
        assert!(e.contains("p_S = inf"), "{e}");
        let e = forge(&|s| s.inputs.q_S = 5.0);
        assert!(e.contains("q_S") && e.contains("declared range"), "{e}");
        let e = forge(&|s| s.model.inputs.values.q_S = 2.0);
        assert!(e.contains("q_S") && e.contains("declared range"), "{e}");
        // The supply holds its input: a rate, or an input time other than the state's, is
        // one no call sequence writes.
        let e = forge(&|s| s.model.inputs.rates.q_S = 1e-3);
        assert!(
            e.contains("dq_S/dt") && e.contains("holds its inputs"),
            "{e}"
        );
        let e = forge(&|s| s.model.inputs.t = 0.2);
        assert!(e.contains("t_inputs") && e.contains("held"), "{e}");
        let e = forge(&|s| s.model.solver.h_next = -1.0);
        assert!(e.contains("h_next"), "{e}");
        let e = forge(&|s| s.last_successful_time = 5.0);
        assert!(
            e.contains("out of order") || e.contains("last successful"),
            "{e}"
        );
    }
}
