//! Logging through the importer's `logMessage` callback (FMI 3.0, 2.3.1).
//!
//! The categories, their switches and the rule of `fmi3SetDebugLogging` are the FMI 2.0
//! layer's ([`fmi2::log::CATEGORIES`], [`fmi2::log::Switches`]): the same seven categories,
//! declared in the FMI 3.0 modelDescription.xml too. As there, warnings, discards, errors
//! and fatals are always passed to the callback (they explain the status the importer
//! receives); other messages only when their category is enabled. FMI 3.0's callback takes
//! the message as plain text (no format string, no instance name: the importer's
//! `instanceEnvironment` identifies the instance).
//!
//! This file holds the one `unsafe` block that calls the callback.

use fmi2::log::{c_string, Category, Switches};

use crate::ffi;

/// The importer's callback and the instance's logging switches.
pub struct Logger {
    callback: ffi::fmi3LogMessageCallback,
    environment: ffi::fmi3InstanceEnvironment,
    switches: Switches,
}

impl Logger {
    /// A logger over `callback` (NULL: nothing is ever passed).
    pub fn new(
        callback: ffi::fmi3LogMessageCallback,
        environment: ffi::fmi3InstanceEnvironment,
        logging_on: bool,
    ) -> Logger {
        Logger {
            callback,
            environment,
            switches: Switches::new(logging_on),
        }
    }

    /// `fmi3SetDebugLogging` (the rule of [`Switches::set_debug_logging`]).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Vec<String> {
        self.switches.set_debug_logging(on, categories)
    }

    pub fn is_enabled(&self, category: Category) -> bool {
        self.switches.is_enabled(category)
    }

    /// Passes `message` to the importer, if `status` is a warning or worse or its category
    /// is enabled.
    pub fn log(&self, status: ffi::fmi3Status, category: Category, message: &str) {
        if !(status != ffi::fmi3OK || self.is_enabled(category)) {
            return;
        }
        let Some(callback) = self.callback else {
            return;
        };
        let category = c_string(category.name());
        let message = c_string(message);
        // SAFETY: `callback` is the importer's function; both pointers are valid
        // NUL-terminated strings that outlive the call.
        unsafe {
            callback(
                self.environment,
                status,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}
