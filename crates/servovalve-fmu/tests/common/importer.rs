//! The tests' FMI 2.0 importer: the project's importer crate, `crates/fmi-import`, which
//! loads the built cdylib with libloading as a simulation tool loads an FMU's binary and
//! calls it through its own declarations (independent of the fmi2 crate's `fmi2.h`), plus
//! the servovalve FMU's defaults.

#![allow(dead_code)]

pub use fmi_import::*;

/// The path of the servovalve FMU's cdylib built with the tests.
pub fn library_path() -> std::path::PathBuf {
    library_path_of("servovalve_fmu")
}

/// `Fmu::load()`: the servovalve FMU built with the tests (in scope with `importer::*`).
pub trait LoadServovalve {
    fn load() -> Fmu;
}

impl LoadServovalve for Fmu {
    fn load() -> Fmu {
        Fmu::load_named("servovalve_fmu", servovalve::variables::GUID)
    }
}
