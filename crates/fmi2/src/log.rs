//! Logging through the importer's `logger` callback.
//!
//! The callbacks are copied at `fmi2Instantiate` (the importer's structure need not outlive
//! the call). The logger is printf-like; every message is passed as the format itself with
//! each `%` doubled and no further argument, so a `%` in a message (a variable name, a path)
//! is never read as a conversion, and a logger that prints the format without expanding it
//! (some ctypes- or Java-based importers do) still shows the message.
//! The categories are the same for every FMU of the project; each FMU declares them as
//! `<LogCategories>` in its modelDescription.xml (each FMU's tests check both lists are
//! the same).
//!
//! Filtering: `fmi2Warning`, `fmi2Discard`, `fmi2Error` and `fmi2Fatal` messages are
//! always passed to the logger (they explain the status the importer receives, whether
//! logging is on or not); all others only when their category is enabled by `loggingOn` at
//! instantiation or by `fmi2SetDebugLogging`. The logger must not call back into the same
//! instance.
//!
//! This file holds the one `unsafe` block that calls the logger (part of the FFI layer).

use std::ffi::{c_char, CString};

use crate::ffi;

/// The log categories, in the order of each modelDescription.xml's `<LogCategories>`
/// (where each is described).
pub const CATEGORIES: [&str; 7] = [
    "logEvents",
    "logSolver",
    "logFmiCalls",
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
];

/// A log category, an index into [`CATEGORIES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    Solver = 1,
    FmiCalls = 2,
    StatusWarning = 3,
    StatusDiscard = 4,
    StatusError = 5,
    StatusFatal = 6,
}

impl Category {
    pub fn name(self) -> &'static str {
        CATEGORIES[self as usize]
    }
}

/// Which categories are enabled: the rule of `fmi2SetDebugLogging` (and of FMI 3.0's
/// `fmi3SetDebugLogging`, which is the same), shared by the FMI 2.0 [`Logger`] and the FMI
/// 3.0 layer's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Switches {
    enabled: [bool; CATEGORIES.len()],
}

impl Switches {
    /// Every category on (`logging_on`) or off.
    pub fn new(logging_on: bool) -> Switches {
        Switches {
            enabled: [logging_on; CATEGORIES.len()],
        }
    }

    /// With no categories, `on` applies to all of them; with categories and `on`, exactly
    /// the named ones are enabled (the standard: only messages of those categories are
    /// then shown); with categories and not `on`, the named ones are disabled. Unknown
    /// names are ignored and returned, for a warning.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Vec<String> {
        if categories.is_empty() {
            self.enabled = [on; CATEGORIES.len()];
            return vec![];
        }
        let mut unknown = vec![];
        let mut wanted = [false; CATEGORIES.len()];
        for c in categories {
            match CATEGORIES.iter().position(|n| n == c) {
                Some(i) => wanted[i] = true,
                None => unknown.push(c.to_string()),
            }
        }
        for (e, w) in self.enabled.iter_mut().zip(wanted) {
            if on {
                *e = w;
            } else if w {
                *e = false;
            }
        }
        unknown
    }

    pub fn is_enabled(&self, category: Category) -> bool {
        self.enabled[category as usize]
    }
}

/// The importer's callbacks and the instance's logging switches.
pub struct Logger {
    logger: ffi::fmi2CallbackLogger,
    environment: ffi::fmi2ComponentEnvironment,
    instance_name: CString,
    switches: Switches,
}

impl Logger {
    /// A logger for `instance_name` (any NUL in it is replaced). `logger` must be non-null.
    pub fn new(
        logger: ffi::fmi2CallbackLogger,
        environment: ffi::fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Logger {
        Logger {
            logger,
            environment,
            instance_name: c_string(instance_name),
            switches: Switches::new(logging_on),
        }
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    /// `fmi2SetDebugLogging` (see [`Switches::set_debug_logging`]).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Vec<String> {
        self.switches.set_debug_logging(on, categories)
    }

    pub fn is_enabled(&self, category: Category) -> bool {
        self.switches.is_enabled(category)
    }

    /// Passes `message` to the importer, if `status` is an error or its category is enabled.
    pub fn log(&self, status: ffi::fmi2Status, category: Category, message: &str) {
        let always = status == ffi::fmi2Warning
            || status == ffi::fmi2Discard
            || status == ffi::fmi2Error
            || status == ffi::fmi2Fatal;
        if !(always || self.is_enabled(category)) {
            return;
        }
        let Some(logger) = self.logger else { return };
        let category = c_string(category.name());
        let format = c_string(&message.replace('%', "%%"));
        // SAFETY: `logger` is the importer's callback, non-null (checked at instantiation);
        // every pointer passed is a valid NUL-terminated string that outlives the call, and
        // the format has no conversion but "%%", so it reads no variadic argument.
        unsafe {
            logger(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                format.as_ptr() as *const c_char,
            )
        }
    }
}

/// A C string from `s`, with any interior NUL replaced by U+FFFD.
pub fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).expect("no NUL left")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn debug_logging_enables_exactly_the_named_categories_and_returns_unknown_names() {
        let mut l = Logger::new(None, std::ptr::null_mut(), "x", true);
        let unknown = l.set_debug_logging(true, &["logSolver", "logNonsense"]);
        assert_eq!(unknown, vec!["logNonsense".to_string()]);
        assert!(
            l.is_enabled(Category::Solver)
                && !l.is_enabled(Category::Events)
                && !l.is_enabled(Category::FmiCalls)
        );
        assert!(l.set_debug_logging(false, &["logSolver"]).is_empty());
        assert!(!l.is_enabled(Category::Solver));
        l.set_debug_logging(true, &[]);
        assert!(l.switches.enabled.iter().all(|e| *e));
        l.set_debug_logging(false, &[]);
        assert!(!l.is_enabled(Category::Solver));
    }
}
