//! What the controller FMU has already told the master: every message is logged once per cause
//! per instance (the SPR verdict once per set of gains, each clamped input once), however often
//! the master configures or steps.

use crate::protection::{CLAMPED_NAMES, Clamped};
use fmi2_slave::Log;

/// The causes already logged.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Notices {
    /// The messages of initialization already logged (a message that changes with the
    /// parameters, the SPR verdict for other gains, say, is a new cause).
    said: Vec<String>,
    clamped: Clamped,
}

impl Notices {
    /// Whether `message` is new (and remember it). Called at initialization only: it allocates.
    pub fn is_new(&mut self, message: &str) -> bool {
        if self.said.iter().any(|m| m == message) {
            return false;
        }
        self.said.push(message.to_owned());
        true
    }

    /// Logs, under `logEvents`, each input that was clamped for the first time at `t`.
    pub fn clamped(&mut self, clamped: Clamped, t: f64, log: &mut Log) {
        let new = clamped & !self.clamped;
        if new == 0 {
            return;
        }
        self.clamped |= new;
        for (bit, name) in CLAMPED_NAMES.iter().enumerate() {
            if new & (1 << bit) != 0 {
                log.event(format_args!(
                    "input {name} outside its validity range at t = {t}: clamped (see {}_max; logged once)",
                    &name[..1]
                ));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_cause_is_new_once() {
        let mut n = Notices::default();
        assert!(n.is_new("a"));
        assert!(!n.is_new("a"));
        assert!(n.is_new("b"));
        assert!(!n.is_new("a"));
        let mut log = Log::silent();
        n.clamped(0b01, 1.0, &mut log);
        n.clamped(0b11, 2.0, &mut log);
        assert_eq!(n.clamped, 0b11);
    }
}
