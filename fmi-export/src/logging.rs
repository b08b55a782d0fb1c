//! Messages to the host through its `fmi2CallbackLogger`, filtered per category by
//! fmi2SetDebugLogging. Error and fatal messages are always passed on.
use crate::types::*;
use std::ffi::CString;

/// The log categories declared in every modelDescription (name, description).
pub const CATEGORIES: [(&str, &str); 7] = [
    ("logEvents", "Log events (initialisation, termination, state changes of the model)"),
    ("logStatusWarning", "Log messages with status fmi2Warning"),
    ("logStatusDiscard", "Log messages with status fmi2Discard"),
    ("logStatusError", "Log messages with status fmi2Error"),
    ("logStatusFatal", "Log messages with status fmi2Fatal"),
    ("logAll", "Log all messages"),
    ("logCalls", "Log every FMI function call"),
];

/// A log category (index into [`CATEGORIES`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    StatusWarning = 1,
    StatusDiscard = 2,
    StatusError = 3,
    StatusFatal = 4,
    All = 5,
    Calls = 6,
}

impl Category {
    pub fn name(self) -> &'static str {
        CATEGORIES[self as usize].0
    }
    fn status(self) -> fmi2Status {
        match self {
            Category::StatusWarning => fmi2Warning,
            Category::StatusDiscard => fmi2Discard,
            Category::StatusError => fmi2Error,
            Category::StatusFatal => fmi2Fatal,
            _ => fmi2OK,
        }
    }
}

/// The host's logger plus the instance's filter.
pub struct Logger {
    callback: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: [bool; CATEGORIES.len()],
}

// The environment pointer is the host's; the FMI standard lets an instance be used from any one
// thread at a time, which is what `Send` expresses.
unsafe impl Send for Logger {}

impl Logger {
    pub fn new(
        callback: fmi2CallbackLogger,
        env: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Logger { callback, env, instance_name: to_cstring(instance_name), enabled: [logging_on; CATEGORIES.len()] }
    }

    /// Turn every category on or off (fmi2SetDebugLogging with nCategories = 0).
    pub fn set_all(&mut self, on: bool) {
        self.enabled = [on; CATEGORIES.len()];
    }

    /// Turn one category on or off; `false` if the name is not a declared category.
    pub fn set_category(&mut self, name: &str, on: bool) -> bool {
        match CATEGORIES.iter().position(|(n, _)| *n == name) {
            Some(i) => {
                self.enabled[i] = on;
                true
            }
            None => false,
        }
    }

    pub fn is_enabled(&self, c: Category) -> bool {
        self.enabled[c as usize] || self.enabled[Category::All as usize]
    }

    /// Pass `msg` to the host if the category is enabled (errors and fatals always).
    pub fn log(&self, c: Category, msg: &str) {
        let always = matches!(c, Category::StatusError | Category::StatusFatal);
        if always || self.is_enabled(c) {
            self.emit(c.status(), c.name(), msg);
        }
    }

    /// Like [`Logger::log`], but the message is formatted only if it is passed on: for the
    /// messages of the normal course of a run (events), which cost nothing while logging is off.
    pub fn log_args(&self, c: Category, msg: std::fmt::Arguments<'_>) {
        let always = matches!(c, Category::StatusError | Category::StatusFatal);
        if always || self.is_enabled(c) {
            match msg.as_str() {
                Some(s) => self.emit(c.status(), c.name(), s),
                None => self.emit(c.status(), c.name(), &msg.to_string()),
            }
        }
    }

    pub fn error(&self, msg: &str) {
        self.log(Category::StatusError, msg)
    }
    pub fn warning(&self, msg: &str) {
        self.log(Category::StatusWarning, msg)
    }

    fn emit(&self, status: fmi2Status, category: &str, msg: &str) {
        let Some(cb) = self.callback else { return };
        let category = to_cstring(category);
        let msg = to_cstring(msg);
        // SAFETY: `cb` is the host's logger (checked non-null at instantiation); all pointers
        // are valid NUL-terminated strings for the duration of the call; the message is passed
        // as the argument of a fixed "%s" format, never as the format itself.
        unsafe {
            cb(self.env, self.instance_name.as_ptr(), status, category.as_ptr(), c"%s".as_ptr(), msg.as_ptr());
        }
    }
}

/// A C string of `s` with interior NULs replaced (never fails).
pub fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default()
}
