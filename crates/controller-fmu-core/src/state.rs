//! The controller's part of a saved FMU state: the model's [`StateRecord`] (time, error
//! integral, the held inputs, parameters) and its byte form. The store's common fields and
//! the header are [`fmi2::snapshot`]'s, and so is the codec of the held inputs
//! (`fmi2::snapshot::write_held`), the same as every FMU's.
//!
//! Byte format: the codec's header (magic `PCFMUST\0`, version 2, GUID, payload length,
//! FNV-1a checksum), the store's fields, then t, z (f64), the held inputs (the inputs, their
//! rates, always zero, and the inputs' time t_inputs, equal to t), parameters. Version 1
//! (before the shared core) had neither the rates nor t_inputs; its states are refused by
//! version, not misread. Every field is validated as strictly as a value set through the
//! API (a rate that is not zero, or a t_inputs other than t, is refused by name; the store
//! then refuses a non-physical state as a whole).
#![forbid(unsafe_code)]

use fmi2::codec::{Reader, Writer};
use fmi2::snapshot::{read_held, read_params, write_held, write_params};
use position_controller::params;
use position_controller::variables::Table;
use position_controller::StateRecord;

pub const MAGIC: &[u8; 8] = b"PCFMUST\0";
pub const FORMAT_VERSION: u32 = 2;

/// The record's payload.
pub fn write_record(r: &StateRecord, w: &mut Writer) {
    w.f64(r.t);
    w.f64(r.z);
    write_held(w, &r.inputs);
    write_params(w, &r.parameters);
}

/// The record, every field validated.
pub fn read_record(r: &mut Reader) -> Result<StateRecord, String> {
    let t = r.finite("t")?;
    let z = r.finite("z")?;
    let inputs = read_held::<Table>(r, t)?;
    let parameters = read_params::<Table>(r)?;
    params::check(&parameters).map_err(|e| format!("model parameters: {e}"))?;
    Ok(StateRecord {
        t,
        z,
        inputs,
        parameters,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{deserialize, serialize, Snapshot};
    use fmi2::{Experiment, State};
    use position_controller::{HeldRecord, Inputs, Parameters};

    fn sample() -> Snapshot {
        let params = Parameters {
            K_i: 321.0,
            ..Parameters::default()
        };
        Snapshot {
            mode: State::StepComplete,
            dirty: false,
            pending_du: Inputs::ZERO,
            params,
            inputs: Inputs {
                x_p: 0.11,
                x_ref: 0.12,
            },
            experiment: Experiment {
                start: 0.1,
                stop: Some(2.0),
                tolerance: None,
            },
            last_successful_time: 0.3,
            model: StateRecord {
                t: 0.3,
                z: -1e-300,
                inputs: HeldRecord {
                    values: Inputs {
                        x_p: 0.13,
                        x_ref: 0.14,
                    },
                    rates: Inputs::ZERO,
                    t: 0.3,
                },
                parameters: params,
            },
        }
    }

    #[test]
    fn round_trip_is_exact_and_every_forged_field_is_refused_by_name() {
        let s = sample();
        assert_eq!(deserialize(&serialize(&s)).unwrap(), s);
        let forge = |f: &dyn Fn(&mut Snapshot)| {
            let mut s = sample();
            f(&mut s);
            deserialize(&serialize(&s)).unwrap_err()
        };
        assert!(forge(&|s| s.model.z = f64::NAN).contains("z = NaN"));
        assert!(forge(&|s| s.params.K_p = -1.0).contains("K_p"));
        assert!(forge(&|s| s.inputs.x_p = 20.0).contains("x_p"));
        assert!(forge(&|s| s.model.inputs.values.x_ref = 20.0).contains("x_ref"));
        // The controller holds its inputs: a rate, or an input time other than the
        // state's, is one no call sequence writes.
        let e = forge(&|s| s.model.inputs.rates.x_ref = 1.0);
        assert!(
            e.contains("dx_ref/dt") && e.contains("holds its inputs"),
            "{e}"
        );
        let e = forge(&|s| s.model.inputs.t = 0.2);
        assert!(e.contains("t_inputs") && e.contains("held"), "{e}");
        let good = serialize(&sample());
        assert!(deserialize(&good[..good.len() - 1])
            .unwrap_err()
            .contains("truncated"));
        // A state of the format before the shared core (version 1) is refused by its
        // version, not misread.
        let mut old = good.clone();
        old[8..12].copy_from_slice(&1u32.to_le_bytes());
        let e = deserialize(&old).unwrap_err();
        assert!(e.contains("version 1") && e.contains("2"), "{e}");
    }
}
