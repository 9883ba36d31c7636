//! controller-fmu: the position controller (crate `position-controller`) as an FMI 2.0
//! co-simulation FMU; this cdylib is `controller.fmu`'s binary (`binaries/linux64/controller.so`).
//!
//! The FMI layer is the shared crate `fmi2`; this crate adds what is the controller's, in
//! the shape of the cylinder FMU's (`crates/cylinder-fmu`):
//! - [`instance`]: [`position_controller::PositionController`] as an [`fmi2::Model`] (the
//!   model's calls only); the instance is `fmi2::Store<ControllerModel>`, the FMI layer's
//!   variable store, with the project's input policy (outside the declared range: clamped,
//!   fmi2Warning; non-finite: refused);
//! - [`state`]: the model record's part of a saved FMU state, its byte form through
//!   `fmi2::snapshot` and `fmi2::codec`; [`Snapshot`], [`serialize`] and [`deserialize`]
//!   are the whole state's (`instance` uses `state`, never the other way).
//!
//! The exports are one line: `fmi2::export_fmi2!(instance::Instance)`.

#![allow(non_snake_case)]

pub mod instance;
pub mod state;

fmi2::export_fmi2!(instance::Instance);

/// A saved instance state of the controller FMU.
pub type Snapshot = fmi2::Snapshot<instance::ControllerModel>;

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
    #[test]
    fn the_fmi_layers_log_categories_are_those_of_the_model_description() {
        let xml = position_controller::variables::MODEL_DESCRIPTION_XML;
        let start = xml.find("<LogCategories>").expect("<LogCategories>");
        let end = xml.find("</LogCategories>").unwrap();
        let declared: Vec<&str> = xml[start..end]
            .split("<Category name=\"")
            .skip(1)
            .map(|s| &s[..s.find('"').unwrap()])
            .collect();
        assert_eq!(declared, fmi2::log::CATEGORIES);
    }
}
