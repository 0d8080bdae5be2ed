//! Messages to the master's logger callback, filtered by the declared log categories.

use crate::Status;
use crate::sys;
use std::ffi::{CStr, CString};
use std::fmt;

/// The log categories every FMU of this project declares in `<LogCategories>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Events,
    Warning,
    Discard,
    Error,
    Fatal,
    All,
}

impl Category {
    pub const ALL: [Category; 6] = [
        Category::Events,
        Category::Warning,
        Category::Discard,
        Category::Error,
        Category::Fatal,
        Category::All,
    ];

    pub const fn name(self) -> &'static CStr {
        match self {
            Category::Events => c"logEvents",
            Category::Warning => c"logStatusWarning",
            Category::Discard => c"logStatusDiscard",
            Category::Error => c"logStatusError",
            Category::Fatal => c"logStatusFatal",
            Category::All => c"logAll",
        }
    }

    pub const fn description(self) -> &'static str {
        match self {
            Category::Events => {
                "Events inside a step: load changes, parameter checks at initialization"
            }
            Category::Warning => "Calls that return fmi2Warning, and why",
            Category::Discard => "Steps that return fmi2Discard, and why",
            Category::Error => "Calls that return fmi2Error, and why (always logged)",
            Category::Fatal => "Internal failures that return fmi2Fatal (always logged)",
            Category::All => "Everything, including per-step integrator statistics",
        }
    }

    const fn bit(self) -> u8 {
        1 << self as u8
    }

    /// The category a message of this status belongs to by default.
    pub const fn of_status(status: Status) -> Category {
        match status {
            Status::Ok => Category::All,
            Status::Warning => Category::Warning,
            Status::Discard => Category::Discard,
            Status::Error => Category::Error,
            Status::Fatal => Category::Fatal,
        }
    }

    /// The category named `name` in `<LogCategories>`.
    pub fn from_name(name: &CStr) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The `<LogCategories>` entries, for the model description.
    pub fn declarations() -> Vec<model_description::LogCategory> {
        Category::ALL
            .into_iter()
            .map(|c| model_description::LogCategory {
                name: c.name().to_str().expect("ASCII"),
                description: c.description(),
            })
            .collect()
    }
}

const ALWAYS: u8 = Category::Error.bit() | Category::Fatal.bit();
const STATUS: u8 = ALWAYS | Category::Warning.bit() | Category::Discard.bit();
const EVERY: u8 = STATUS | Category::Events.bit() | Category::All.bit();

/// The master's logger plus the categories it asked for. Errors and fatal errors always reach
/// the master; warnings and discards unless switched off; events and `logAll` only with debug
/// logging on.
pub struct Log {
    callback: sys::fmi2CallbackLogger,
    environment: sys::fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: u8,
    /// Worst status logged since the last [`Log::take_worst`]: a call whose model logged a
    /// warning returns fmi2Warning.
    worst: Status,
}

// SAFETY: the logger callback and its environment pointer belong to the master, which by the
// FMI standard may call an instance from any one thread at a time; the pointers are only
// passed back to the master, never dereferenced here.
unsafe impl Send for Log {}

impl Log {
    pub fn new(
        callback: sys::fmi2CallbackLogger,
        environment: sys::fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Self {
        Log {
            callback,
            environment,
            instance_name,
            enabled: if logging_on { EVERY } else { STATUS },
            worst: Status::Ok,
        }
    }

    /// A logger that drops every message (unit tests and FMU-less use of a model).
    pub fn silent() -> Self {
        Log::new(None, std::ptr::null_mut(), c"silent".into(), false)
    }

    pub fn instance_name(&self) -> &CStr {
        &self.instance_name
    }

    /// Whether a message of `category` would reach the master (check before formatting costly
    /// text on a hot path).
    pub fn enabled(&self, category: Category) -> bool {
        self.callback.is_some() && (self.enabled | ALWAYS) & category.bit() != 0
    }

    pub fn set_all(&mut self, on: bool) {
        self.enabled = if on { EVERY } else { 0 };
    }

    pub fn set(&mut self, category: Category, on: bool) {
        if on {
            self.enabled |= category.bit();
        } else {
            self.enabled &= !category.bit();
        }
    }

    /// Logs a message with `status` in `category`.
    pub fn log(&mut self, status: Status, category: Category, args: fmt::Arguments<'_>) {
        self.worst = self.worst.max(status);
        if !self.enabled(category) {
            return;
        }
        let text = match args.as_str() {
            Some(s) => s.to_owned(),
            None => args.to_string(),
        };
        // An interior NUL would cut the message short: show it instead.
        let text = CString::new(text.replace('\0', "\\0")).expect("NULs replaced");
        if let Some(callback) = self.callback {
            // SAFETY: the callback comes from the master's fmi2CallbackFunctions; the format is a
            // constant "%s" and its one argument a valid NUL-terminated string, so user text is
            // never read as a format.
            unsafe {
                callback(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status.to_sys(),
                    category.name().as_ptr(),
                    c"%s".as_ptr(),
                    text.as_ptr(),
                )
            };
        }
    }

    /// Logs with the category that belongs to `status`.
    pub fn status(&mut self, status: Status, args: fmt::Arguments<'_>) {
        self.log(status, Category::of_status(status), args);
    }

    pub fn error(&mut self, args: fmt::Arguments<'_>) {
        self.status(Status::Error, args);
    }

    pub fn warning(&mut self, args: fmt::Arguments<'_>) {
        self.status(Status::Warning, args);
    }

    /// An OK-level message about an event (load step, initialization report).
    pub fn event(&mut self, args: fmt::Arguments<'_>) {
        self.log(Status::Ok, Category::Events, args);
    }

    /// The worst status logged since the last call, and reset it.
    pub fn take_worst(&mut self) -> Status {
        std::mem::replace(&mut self.worst, Status::Ok)
    }
}
