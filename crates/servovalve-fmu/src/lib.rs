//! servovalve-fmu: the servovalve model (crate `servovalve`) as an FMI 2.0 co-simulation
//! FMU; this cdylib is the FMU's binary.
//!
//! The FMI layer is the shared crate `fmi2` (C types, call table, logging, the generic
//! bodies of the 34 exports); this crate adds what is the servovalve's:
//! - [`instance`]: one instance in safe Rust, wrapping [`servovalve::valve::Servovalve`]
//!   and the variable table of modelDescription.xml, as an [`fmi2::Slave`], with this
//!   FMU's policy for inputs outside their declared range (clamped, with a warning);
//! - [`state`]: saved FMU states and their versioned, checksummed, validated byte form.
//!
//! Dependencies inside the crate point one way: `instance` uses `state`. Both apply the
//! FMI layer's per-variable rules (`fmi2::vars`) to the model's own table directly.
//!
//! The exports themselves are one line: `fmi2::export_fmi2!(instance::Instance)`.
//!
//! There is no global mutable state: each instance owns everything it uses, so instances
//! in one process, on one thread or many, are independent.

#![allow(non_snake_case)]

pub mod instance;
pub mod state;

fmi2::export_fmi2!(instance::Instance);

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
