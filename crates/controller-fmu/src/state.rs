//! The controller's part of a saved FMU state: the model's [`StateRecord`] (time, error
//! integral, inputs, parameters) and its byte form. The store's common fields and the
//! header are [`fmi2::snapshot`]'s.
//!
//! Byte format: the codec's header (magic `PCFMUST\0`, version 1, GUID, payload length,
//! FNV-1a checksum), the store's fields, then t, z (f64), inputs, parameters; every field
//! validated as strictly as a value set through the API.
#![forbid(unsafe_code)]

use fmi2::codec::{Reader, Writer};
use fmi2::snapshot::{read_inputs, read_params, write_inputs, write_params};
use position_controller::params;
use position_controller::variables::Table;
use position_controller::StateRecord;

use crate::instance::ControllerModel;

pub const MAGIC: &[u8; 8] = b"PCFMUST\0";
pub const FORMAT_VERSION: u32 = 1;

/// A saved instance state of the controller FMU.
pub type Snapshot = fmi2::Snapshot<ControllerModel>;

/// The record's payload.
pub fn write_record(r: &StateRecord, w: &mut Writer) {
    w.f64(r.t);
    w.f64(r.z);
    write_inputs(w, &r.inputs);
    write_params(w, &r.parameters);
}

/// The record, every field validated.
pub fn read_record(r: &mut Reader) -> Result<StateRecord, String> {
    let t = r.finite("t")?;
    let z = r.finite("z")?;
    let inputs = read_inputs::<Table>(r)?;
    let parameters = read_params::<Table>(r)?;
    params::check(&parameters).map_err(|e| format!("model parameters: {e}"))?;
    Ok(StateRecord {
        t,
        z,
        inputs,
        parameters,
    })
}

/// The serialized form of `s`.
pub fn serialize(s: &Snapshot) -> Vec<u8> {
    fmi2::snapshot::serialize(s)
}

/// Reads a serialized state; the error says what is wrong.
pub fn deserialize(bytes: &[u8]) -> Result<Snapshot, String> {
    fmi2::snapshot::deserialize(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::{Experiment, State};
    use position_controller::{Inputs, Parameters};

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
                inputs: Inputs {
                    x_p: 0.13,
                    x_ref: 0.14,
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
        let good = serialize(&sample());
        assert!(deserialize(&good[..good.len() - 1])
            .unwrap_err()
            .contains("truncated"));
    }
}
