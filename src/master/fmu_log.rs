//! Shows what the FMUs log (through the `fmi` importer's bridge to the `log` crate) on standard
//! error, so that a refused call or a discarded step tells the user why. Each distinct message
//! is shown once: a sweep instantiates the same FMU dozens of times.

use std::cell::RefCell;
use std::collections::HashSet;
use std::sync::Mutex;

thread_local! {
    /// The last message an FMU logged on this thread: the FMU logs from inside the call, on the
    /// caller's thread, so this is the cause of the last refusal made to this thread.
    static LAST_CAUSE: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// The last warning, error or discard message an FMU logged on this thread since the last call.
pub fn take_last_cause() -> Option<String> {
    LAST_CAUSE.with(|c| c.borrow_mut().take())
}

struct StderrLog {
    seen: Mutex<HashSet<String>>,
}

impl log::Log for StderrLog {
    fn enabled(&self, m: &log::Metadata) -> bool {
        // fmi-sys maps fmi2Warning to Warn, fmi2Error/Fatal to Error and fmi2Discard to Trace.
        m.level() != log::Level::Info && m.level() != log::Level::Debug
    }

    fn log(&self, record: &log::Record) {
        if record.module_path() != Some("logger") || !self.enabled(record.metadata()) {
            return;
        }
        let what = match record.level() {
            log::Level::Error => "error",
            log::Level::Warn => "warning",
            _ => "discard",
        };
        let line = format!("[{}] {what}: {}", record.target(), record.args());
        LAST_CAUSE.with(|c| *c.borrow_mut() = Some(line.clone()));
        if self
            .seen
            .lock()
            .map(|mut s| s.insert(line.clone()))
            .unwrap_or(true)
        {
            eprintln!("{line}");
        }
    }

    fn flush(&self) {}
}

/// Installs the logger (once; later calls do nothing).
pub fn init() {
    if log::set_boxed_logger(Box::new(StderrLog {
        seen: Mutex::new(HashSet::new()),
    }))
    .is_ok()
    {
        log::set_max_level(log::LevelFilter::Trace);
    }
}
