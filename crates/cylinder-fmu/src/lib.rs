//! cylinder-fmu: the cylinder/load model (crate `cylinder`) as an FMI 2.0 co-simulation
//! FMU; this cdylib is `cylinder.fmu`'s binary (`binaries/linux64/cylinder.so`).
//!
//! The FMI layer is the shared crate `fmi2` (the same as the servovalve FMU's); this crate
//! adds what is the cylinder's:
//! - [`instance`]: [`cylinder::Cylinder`] and its coupling monitor as an [`fmi2::Model`]
//!   (the model's calls only); the instance is `fmi2::Store<CylinderModel>`, the FMI
//!   layer's variable store, with the project's input policy (outside the declared range:
//!   clamped, fmi2Warning; non-finite: refused) and step policy (a step that ends in a
//!   non-physical state, or that the solver cannot complete, is discarded with a message
//!   and the instance stays at the start of the step);
//! - [`state`]: the model record's part of a saved FMU state (with the monitor), its
//!   byte form through `fmi2::snapshot` and `fmi2::codec`; [`Snapshot`], [`serialize`]
//!   and [`deserialize`] are the whole state's (`instance` uses `state`, never the other
//!   way).
//!
//! The exports are one line: `fmi2::export_fmi2!(instance::Instance)`.

#![allow(non_snake_case)]

pub mod instance;
pub mod state;

fmi2::export_fmi2!(instance::Instance);

/// A saved instance state of the cylinder FMU.
pub type Snapshot = fmi2::Snapshot<instance::CylinderModel>;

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
        let xml = cylinder::variables::MODEL_DESCRIPTION_XML;
        let start = xml.find("<LogCategories>").expect("<LogCategories>");
        let end = xml.find("</LogCategories>").unwrap();
        let declared: Vec<&str> = xml[start..end]
            .split("<Category name=\"")
            .skip(1)
            .map(|s| &s[..s.find('"').unwrap()])
            .collect();
        assert_eq!(declared, fmi2::log::CATEGORIES);
    }

    #[test]
    fn the_model_identifier_and_guid_are_the_cylinders_own() {
        assert_eq!(cylinder::variables::MODEL_IDENTIFIER, "cylinder");
        assert_ne!(cylinder::variables::GUID, servovalve_guid());
    }

    /// The servovalve's GUID, read from its modelDescription.xml (not a dependency).
    fn servovalve_guid() -> String {
        let xml = include_str!("../../../modelDescription/modelDescription.xml");
        let at = xml.find("guid=\"").unwrap() + 6;
        xml[at..at + xml[at..].find('"').unwrap()].to_string()
    }
}
