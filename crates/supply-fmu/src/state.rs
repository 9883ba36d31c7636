//! The supply's part of a saved FMU state: the model's [`StateRecord`] and its byte form.
//! The store's common fields (mode, experiment, the importer's parameters and inputs) and
//! the header are [`fmi2::snapshot`]'s.
//!
//! Byte format: the codec's header (magic `SPFMUST\0`, version 1, GUID, payload length,
//! FNV-1a checksum), the store's fields, then the model record: t, x (u32 count and the
//! values p_P, q_l, p_S), inputs, parameters, h_next, the five solver counters (u64).
//! Every field of a (possibly forged) record is validated as strictly as a value set
//! through the API (the store then refuses a state that is non-physical as a whole).
#![forbid(unsafe_code)]

use fmi2::codec::{Reader, Writer};
use fmi2::snapshot::{read_inputs, read_params, write_inputs, write_params};
use hydraulic_supply::equations::N;
use hydraulic_supply::params;
use hydraulic_supply::variables::Table;
use hydraulic_supply::{SolverStats, StateRecord};

use crate::instance::SupplyModel;

pub const MAGIC: &[u8; 8] = b"SPFMUST\0";
pub const FORMAT_VERSION: u32 = 1;

/// A saved instance state of the supply FMU.
pub type Snapshot = fmi2::Snapshot<SupplyModel>;

/// The record's payload.
pub fn write_record(r: &StateRecord, w: &mut Writer) {
    w.f64(r.t);
    w.u32(r.x.len() as u32);
    for v in r.x {
        w.f64(v);
    }
    write_inputs(w, &r.inputs);
    write_params(w, &r.parameters);
    w.f64(r.h_next);
    for c in [
        r.stats.steps,
        r.stats.rejected,
        r.stats.rhs_evals,
        r.stats.jac_evals,
        r.stats.lu_decomps,
    ] {
        w.u64(c);
    }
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
    let inputs = read_inputs::<Table>(r)?;
    let parameters = read_params::<Table>(r)?;
    params::check(&parameters).map_err(|e| format!("model parameters: {e}"))?;
    let h_next = r.finite("h_next")?;
    if h_next < 0.0 {
        return Err(format!("h_next = {h_next:e} is negative"));
    }
    let stats = SolverStats {
        steps: r.u64("steps")?,
        rejected: r.u64("rejected")?,
        rhs_evals: r.u64("rhs_evals")?,
        jac_evals: r.u64("jac_evals")?,
        lu_decomps: r.u64("lu_decomps")?,
    };
    Ok(StateRecord {
        t,
        x,
        inputs,
        parameters,
        h_next,
        stats,
    })
}

/// The serialized form of `s`.
pub fn serialize(s: &Snapshot) -> Vec<u8> {
    fmi2::snapshot::serialize(s)
}

/// Reads a serialized state; the error says what is wrong with the bytes or which field
/// is not acceptable.
pub fn deserialize(bytes: &[u8]) -> Result<Snapshot, String> {
    fmi2::snapshot::deserialize(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::{Experiment, State};
    use hydraulic_supply::{Inputs, Parameters};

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
            inputs: Inputs { q_S: 1e-4 },
            experiment: Experiment {
                start: 0.1,
                stop: Some(2.0),
                tolerance: Some(1e-7),
            },
            last_successful_time: 0.3,
            model: StateRecord {
                t: 0.3,
                x: [205e5, 2e-4, -1e-300],
                inputs: Inputs { q_S: -3e-5 },
                parameters: params,
                h_next: 1e-5,
                stats: SolverStats {
                    steps: 1,
                    rejected: 2,
                    rhs_evals: 3,
                    jac_evals: 4,
                    lu_decomps: 5,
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
        let e = forge(&|s| s.model.h_next = -1.0);
        assert!(e.contains("h_next"), "{e}");
        let e = forge(&|s| s.last_successful_time = 5.0);
        assert!(
            e.contains("out of order") || e.contains("last successful"),
            "{e}"
        );
    }
}
