//! When a time counts as reached: the one rule for every comparison of times in the FMUs (load
//! steps, event times, stopTime, the communication point against the instance's time).
//!
//! Masters compute communication points either as k h or by adding up steps (t += h); the two
//! differ by rounding, and the sum drifts: after n steps by up to about n ulp(t) (at t = 10 s and
//! h = 1 ms, t_10000 = 9.999999999999897 instead of 10). A time compared exactly would then fall
//! on either side of an event sitting on a communication point, and the model would apply it one
//! step late for one master and on time for the other.
//!
//! The tolerance is [`TIME_RTOL`] relative to the time scale, with 1 s as the smallest scale:
//! 1e-9 max(1, |t|). It covers the drift of ten million summed steps (n ulp(t) ~ n 2.2e-16 |t|)
//! at any t, and it lies six orders below the smallest step these FMUs are meant for (1e-3 s in
//! the paper, 1e-4 s in the sweep; times are resolved to 1e-9 s up to 1 s and to 1e-9 relative
//! beyond), so it never merges two communication points. The floor of 1 s keeps it from
//! vanishing near t = 0, where a relative tolerance would be exact comparison again.

/// Relative tolerance of time comparisons.
pub const TIME_RTOL: f64 = 1e-9;

/// The tolerance around the time `t`: 1e-9 max(1, |t|).
pub fn time_tolerance(t: f64) -> f64 {
    TIME_RTOL * t.abs().max(1.0)
}

/// Whether the instant `event` has been reached at time `t`: `t >= event` up to the tolerance
/// around `event`.
pub fn time_reached(t: f64, event: f64) -> bool {
    t >= event - time_tolerance(event)
}

/// Whether `a` and `b` are the same instant up to the tolerance.
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= time_tolerance(a.abs().max(b.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summed_steps_reach_the_event_they_sit_on() {
        let (mut t, h) = (0.0_f64, 1e-3);
        for _ in 0..10_000 {
            t += h;
        }
        assert_eq!(t, 9.999_999_999_999_897);
        assert!(t < 10.0 && time_reached(t, 10.0) && same_time(t, 10.0));
        // One step before is not the event.
        assert!(!time_reached(t - h, 10.0));
        assert!(!time_reached(10.0 - 2e-8, 10.0) && time_reached(10.0 - 0.9e-8, 10.0));
    }

    #[test]
    fn the_tolerance_has_a_floor_of_one_second() {
        assert_eq!(time_tolerance(0.0), 1e-9);
        assert_eq!(time_tolerance(-0.5), 1e-9);
        assert!((time_tolerance(1e3) - 1e-6).abs() < 1e-21);
        assert!(time_reached(-0.9e-9, 0.0) && !time_reached(-1.1e-9, 0.0));
        assert!(same_time(1e6, 1e6 + 1e-4) && !same_time(1e6, 1e6 + 2e-3));
    }
}
