//! The mover's mass over time: M(t) = M0 + sum of the load steps with t >= time_i + m_ext.
//!
//! The paper's scenario (sec. 4) adds 1 kg at 10 s and 1 kg at 20 s: M = 1, 2, 3 kg, and at
//! exactly t = 10 the mass is already 2 (steps are right-continuous). `m_ext` is an input set by
//! the master and held over a communication step. Fixed size, no allocation.
//!
//! A step time counts as reached when t is within the tolerance of
//! [`model_description::time_reached`] (1e-9 max(1, |t|)): a master that adds up its steps
//! arrives at 9.999999999999897 for 10 s and must see the step where a master computing k h
//! does. A step within that tolerance of the end of an interval happens at its end.

use model_description::{time_reached, time_tolerance};

/// One load change: `mass` [kg] is added at `time` [s] (negative: unloading, 0: inactive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadStep {
    pub time: f64,
    pub mass: f64,
}

impl LoadStep {
    /// A step with no mass change, which never triggers an event.
    pub const NONE: LoadStep = LoadStep {
        time: 0.0,
        mass: 0.0,
    };

    fn is_active(&self) -> bool {
        self.mass != 0.0
    }
}

/// Two load steps, in any order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadSchedule {
    pub steps: [LoadStep; 2],
}

impl Default for LoadSchedule {
    fn default() -> Self {
        Self::PAPER
    }
}

impl LoadSchedule {
    /// The paper's scenario (sec. 4): +1 kg at 10 s, +1 kg at 20 s.
    pub const PAPER: LoadSchedule = LoadSchedule {
        steps: [
            LoadStep {
                time: 10.0,
                mass: 1.0,
            },
            LoadStep {
                time: 20.0,
                mass: 1.0,
            },
        ],
    };

    /// No load changes: M(t) = M0 + m_ext.
    pub const NONE: LoadSchedule = LoadSchedule {
        steps: [LoadStep::NONE; 2],
    };

    /// Sum of the mass of the steps that have happened at t (t >= time_i, to the tolerance).
    pub fn added_mass(&self, t: f64) -> f64 {
        self.steps
            .iter()
            .filter(|s| s.is_active() && time_reached(t, s.time))
            .map(|s| s.mass)
            .sum()
    }

    /// The number of load steps in (t, t_end]: not reached at t, reached at t_end.
    pub fn events_in(&self, t: f64, t_end: f64) -> usize {
        self.steps
            .iter()
            .filter(|s| s.is_active() && !time_reached(t, s.time) && time_reached(t_end, s.time))
            .count()
    }

    /// Total mass M(t) = m0 + added_mass(t) + m_ext.
    pub fn mass(&self, m0: f64, t: f64, m_ext: f64) -> f64 {
        m0 + self.added_mass(t) + m_ext
    }

    /// The earliest load-step time strictly inside (t, t_end), where an integration over
    /// [t, t_end] must stop and restart with the new mass: not reached at t, and not within the
    /// tolerance of t_end (such a step happens at t_end).
    pub fn next_event(&self, t: f64, t_end: f64) -> Option<f64> {
        self.steps
            .iter()
            .filter(|s| {
                s.is_active() && !time_reached(t, s.time) && s.time + time_tolerance(s.time) < t_end
            })
            .map(|s| s.time)
            .fold(None, |best: Option<f64>, ti| {
                Some(best.map_or(ti, |b| b.min(ti)))
            })
    }

    /// Checks the schedule for a given `m0` and held `m_ext`: all finite, m0 > 0, and the total
    /// mass positive at every stage (before any step and after each one).
    pub fn validate(&self, m0: f64, m_ext: f64) -> Result<(), String> {
        if !m0.is_finite() || m0 <= 0.0 {
            return Err(format!("M0 = {m0}: must be finite and > 0"));
        }
        if !m_ext.is_finite() {
            return Err(format!("m_load = {m_ext}: must be finite"));
        }
        for (i, s) in self.steps.iter().enumerate() {
            let n = i + 1;
            if !s.time.is_finite() {
                return Err(format!("load{n}_time = {}: must be finite", s.time));
            }
            if !s.mass.is_finite() {
                return Err(format!("load{n}_mass = {}: must be finite", s.mass));
            }
        }
        let before = m0 + m_ext;
        if before <= 0.0 {
            return Err(format!(
                "M0 + m_load = {m0} + {m_ext} = {before} kg: the mass must stay > 0"
            ));
        }
        // The mass is piecewise constant: checking it at each step time covers every stage.
        for s in self.steps.iter().filter(|s| s.is_active()) {
            let m = self.mass(m0, s.time, m_ext);
            if m <= 0.0 {
                return Err(format!(
                    "mass after the load step at t = {} s is {m} kg (M0 = {m0}, m_load = \
                     {m_ext}, steps {:?}): the mass must stay > 0",
                    s.time, self.steps
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_schedule_is_right_continuous() {
        let l = LoadSchedule::default();
        assert_eq!(l.mass(1.0, 0.0, 0.0), 1.0);
        assert_eq!(l.mass(1.0, 9.999_999, 0.0), 1.0);
        assert_eq!(l.mass(1.0, 10.0, 0.0), 2.0);
        assert_eq!(l.mass(1.0, 19.9, 0.0), 2.0);
        assert_eq!(l.mass(1.0, 20.0, 0.0), 3.0);
        assert_eq!(l.mass(1.0, 30.0, 0.5), 3.5);
    }

    #[test]
    fn next_event_is_strictly_inside() {
        let l = LoadSchedule::default();
        assert_eq!(l.next_event(9.0, 11.0), Some(10.0));
        assert_eq!(l.next_event(10.0, 11.0), None);
        assert_eq!(l.next_event(9.0, 10.0), None);
        assert_eq!(l.next_event(0.0, 30.0), Some(10.0));
        assert_eq!(l.next_event(10.0, 30.0), Some(20.0));
        // Order of the steps does not matter; an inactive step is no event.
        let swapped = LoadSchedule {
            steps: [l.steps[1], l.steps[0]],
        };
        assert_eq!(swapped.next_event(0.0, 30.0), Some(10.0));
        let one = LoadSchedule {
            steps: [
                LoadStep {
                    time: 5.0,
                    mass: 0.0,
                },
                l.steps[1],
            ],
        };
        assert_eq!(one.next_event(0.0, 30.0), Some(20.0));
        assert_eq!(LoadSchedule::NONE.next_event(-1.0, 1.0), None);
    }

    #[test]
    fn step_times_are_reached_to_the_tolerance() {
        let l = LoadSchedule::default();
        // 10000 steps of 1 ms added up, and 20000.
        let (t10, t20) = (9.999_999_999_999_897, 19.999_999_999_999_574);
        assert_eq!(l.mass(1.0, t10, 0.0), 2.0);
        assert_eq!(l.mass(1.0, t20, 0.0), 3.0);
        assert_eq!(l.mass(1.0, 10.0 - 2e-8, 0.0), 1.0);
        // A step within the tolerance of the end of an interval happens at its end, not inside.
        assert_eq!(l.next_event(t10 - 1e-3, t10), None);
        assert_eq!(l.events_in(t10 - 1e-3, t10), 1);
        assert_eq!(l.next_event(t10, t10 + 1e-3), None);
        assert_eq!(l.events_in(t10, t10 + 1e-3), 0);
        // k h overshooting the step by rounding: no sliver of an interval before it.
        assert_eq!(l.next_event(9.9, 10.000_000_000_000_002), None);
        assert_eq!(l.events_in(9.9, 10.000_000_000_000_002), 1);
        assert_eq!(l.next_event(9.0, 11.0), Some(10.0));
        assert_eq!(l.events_in(0.0, 30.0), 2);
    }

    #[test]
    fn validation() {
        let l = LoadSchedule::default();
        assert!(l.validate(1.0, 0.0).is_ok());
        assert!(l.validate(1.0, -0.5).is_ok());
        assert!(l.validate(0.0, 0.0).unwrap_err().starts_with("M0 = 0"));
        assert!(l.validate(1.0, -1.0).is_err());
        assert!(l.validate(1.0, f64::NAN).is_err());
        let unloading = LoadSchedule {
            steps: [
                LoadStep {
                    time: 1.0,
                    mass: -0.5,
                },
                LoadStep {
                    time: 2.0,
                    mass: -0.6,
                },
            ],
        };
        let msg = unloading.validate(1.0, 0.0).unwrap_err();
        assert!(msg.contains("t = 2 s"), "{msg}");
        assert!(unloading.validate(1.2, 0.0).is_ok());
        let nan_time = LoadSchedule {
            steps: [
                LoadStep {
                    time: f64::NAN,
                    mass: 1.0,
                },
                LoadStep::NONE,
            ],
        };
        assert!(
            nan_time
                .validate(1.0, 0.0)
                .unwrap_err()
                .starts_with("load1_time")
        );
    }
}
