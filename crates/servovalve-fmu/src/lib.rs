//! servovalve-fmu: the servovalve model (crate `servovalve`) as an FMI 2.0 co-simulation
//! FMU; this cdylib is the FMU's binary.
//!
//! The FMI layer is the shared crate `fmi2` (C types, call table, logging, the generic
//! bodies of the 34 exports); this crate adds what is the servovalve's:
//! - [`instance`]: [`servovalve::valve::Servovalve`] as an [`fmi2::Model`] (the model's
//!   calls only); the instance is `fmi2::Store<Valve>`, the FMI layer's variable store,
//!   which applies the per-variable rules, the input clamping policy, the time checks and
//!   the FMU-state format to the model's own table;
//! - [`state`]: the model record's part of a saved FMU state (versioned, checksummed,
//!   every field validated); [`Snapshot`], [`serialize`] and [`deserialize`] are the whole
//!   state's (`instance` uses `state`, never the other way).
//!
//! The exports themselves are one line: `fmi2::export_fmi2!(instance::Instance)`.
//!
//! There is no global mutable state: each instance owns everything it uses, so instances
//! in one process, on one thread or many, are independent.

#![allow(non_snake_case)]

pub mod instance;
pub mod state;

fmi2::export_fmi2!(instance::Instance);

/// A saved instance state of the valve FMU.
pub type Snapshot = fmi2::Snapshot<instance::Valve>;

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
    #[test]
    fn the_fmi_layers_log_categories_are_those_of_the_model_description() {
        let xml = servovalve::variables::MODEL_DESCRIPTION_XML;
        let start = xml
            .find("<LogCategories>")
            .expect("modelDescription.xml declares <LogCategories>");
        let end = xml.find("</LogCategories>").unwrap();
        let declared: Vec<&str> = xml[start..end]
            .split("<Category name=\"")
            .skip(1)
            .map(|s| &s[..s.find('"').unwrap()])
            .collect();
        assert_eq!(declared, fmi2::log::CATEGORIES);
    }
}
