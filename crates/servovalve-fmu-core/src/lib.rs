//! servovalve-fmu-core: the servovalve model as an [`fmi2::Model`] and its saved FMU state, the part of
//! the FMU that does not depend on the FMI version. Two thin cdylibs export it:
//! `servovalve-fmu` (FMI 2.0, `fmi2::export_fmi2!`) and `servovalve-fmu3` (FMI 3.0,
//! `fmi3::export_fmi3!`), so the two FMUs run the same compiled model glue and neither
//! binary carries the other's exports.
//! - [`instance`]: the model as an [`fmi2::Model`] (the model's calls only); the instance
//!   is `fmi2::Store<..>`, the FMI layer's variable store;
//! - [`state`]: the model record's part of a saved FMU state (versioned, checksummed, every
//!   field validated); [`Snapshot`], [`serialize`] and [`deserialize`] are the whole
//!   state's (`instance` uses `state`, never the other way).
#![forbid(unsafe_code)]
#![allow(non_snake_case)]

pub mod instance;
pub mod state;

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
