//! The checked calls: the same FMI functions as the raw calls in `fmu.rs`, with the status
//! turned into a Result. fmi2OK and fmi2Warning are success (a warning is logged, and the
//! log stays with the instance); fmi2Discard, fmi2Error and fmi2Fatal become
//! [`Error::Status`] naming the function, with the first entries of the FMU's log.

use std::ffi::c_int;
use std::path::PathBuf;

use crate::api::*;
use crate::fmu::{Fmu, Instance, LogEntry};

/// What went wrong in importing or driving an FMU.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// The binary does not load (not a shared library, wrong platform, missing file).
    Load { path: PathBuf, reason: String },
    /// The binary loads but lacks some of the 44 functions (named, in the standard's
    /// order; the loader's reason for the first).
    Missing {
        names: Vec<&'static str>,
        reason: String,
    },
    /// An output that the run records is not finite.
    NotFinite {
        value_reference: u32,
        value: f64,
        time: f64,
    },
    /// fmi2Instantiate returned NULL.
    Instantiate { log: Vec<LogEntry> },
    /// A function returned fmi2Discard, fmi2Error or fmi2Fatal.
    Status {
        function: String,
        status: Status,
        log: Vec<LogEntry>,
    },
    /// A file an importer reads (modelDescription.xml, a cross-check file) is not as the
    /// standard describes it.
    File { path: PathBuf, reason: String },
}

/// How many log entries an error shows.
const SHOWN: usize = 5;

fn fmt_log(f: &mut std::fmt::Formatter<'_>, log: &[LogEntry]) -> std::fmt::Result {
    if log.is_empty() {
        return Ok(());
    }
    let shown: Vec<String> = log.iter().take(SHOWN).map(|e| e.to_string()).collect();
    write!(f, "; FMU log: {}", shown.join(" | "))
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::Load { path, reason } => write!(f, "cannot load {}: {reason}", path.display()),
            Error::Missing { names, reason } => write!(
                f,
                "the library does not export {} ({} of the 44 FMI 2.0 functions): {reason}",
                names.join(", "),
                names.len()
            ),
            Error::NotFinite {
                value_reference,
                value,
                time,
            } => write!(
                f,
                "the real with value reference {value_reference} is {value} at t = {time}"
            ),
            Error::Instantiate { log } => {
                write!(f, "fmi2Instantiate returned NULL")?;
                fmt_log(f, log)
            }
            Error::Status {
                function,
                status,
                log,
            } => {
                write!(f, "{function} returned status {status}")?;
                fmt_log(f, log)
            }
            Error::File { path, reason } => write!(f, "{}: {reason}", path.display()),
        }
    }
}

impl std::error::Error for Error {}

impl Fmu {
    /// A co-simulation instance of this FMU's GUID, with the given resource location and
    /// logging switch; [`Error::Instantiate`] with the FMU's log if it returns NULL.
    pub fn try_instantiate_cs(
        &self,
        name: &str,
        resources: Option<&str>,
        logging_on: bool,
    ) -> Result<Instance<'_>, Error> {
        self.try_instantiate(name, CO_SIMULATION, &self.guid, resources, logging_on)
            .map_err(|log| Error::Instantiate { log })
    }
}

impl Instance<'_> {
    /// Ok for fmi2OK and fmi2Warning, else the error naming `function`.
    pub fn check(&self, status: Status, function: impl Into<String>) -> Result<(), Error> {
        if status == OK || status == WARNING {
            Ok(())
        } else {
            Err(Error::Status {
                function: function.into(),
                status,
                log: self.take_logs(),
            })
        }
    }

    /// fmi2SetupExperiment with a tolerance and a stop time.
    pub fn try_setup(&self, tolerance: f64, start: f64, stop: f64) -> Result<(), Error> {
        let s = self.setup(Some(tolerance), start, Some(stop));
        self.check(s, "fmi2SetupExperiment")
    }

    pub fn try_enter_init(&self) -> Result<(), Error> {
        self.check(self.enter_init(), "fmi2EnterInitializationMode")
    }

    pub fn try_exit_init(&self) -> Result<(), Error> {
        self.check(self.exit_init(), "fmi2ExitInitializationMode")
    }

    pub fn try_set_real(&self, vrs: &[u32], values: &[f64]) -> Result<(), Error> {
        self.check(self.set_real(vrs, values), "fmi2SetReal")
    }

    pub fn try_get_real(&self, vrs: &[u32]) -> Result<Vec<f64>, Error> {
        let (s, v) = self.get_real(vrs);
        self.check(s, "fmi2GetReal").map(|()| v)
    }

    pub fn try_get_boolean(&self, vrs: &[u32]) -> Result<Vec<bool>, Error> {
        let (s, v) = self.get_boolean(vrs);
        self.check(s, "fmi2GetBoolean")
            .map(|()| v.into_iter().map(|b| b != 0).collect())
    }

    /// fmi2DoStep with noSetFMUStatePriorToCurrentPoint = true (a run that never goes
    /// back, such as the cross-check experiment).
    pub fn try_do_step(&self, t: f64, h: f64) -> Result<(), Error> {
        // SAFETY: the live instance of this library.
        let s = unsafe { (self.api().do_step)(self.c, t, h, 1 as c_int) };
        self.check(s, format!("fmi2DoStep at t = {t}"))
    }

    pub fn try_terminate(&self) -> Result<(), Error> {
        self.check(self.terminate(), "fmi2Terminate")
    }
}
