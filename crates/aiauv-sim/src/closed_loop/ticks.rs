//! A sensor's clock: ticks every `period` from a first tick, moved past the time of a call.
//! Shared by the base's pose sensor and the sonar, so that neither can stall on a period the
//! time's floats cannot resolve.

/// The most periods a call counts through one by one; further behind, the clock moves straight
/// to the first tick after the call (every skipped tick would be unsampled anyway). A period
/// within 1.5 float spacings of the tick rounds to one spacing a step, so a count takes at most
/// ~1.5 × this many steps.
const MAX_SKIPPED_TICKS: f64 = 1e6;

/// The first tick after `t` of a clock whose next tick is `next`, ticking every `period > 0`.
///
/// Within [`MAX_SKIPPED_TICKS`] the ticks are counted one by one (`next + period + period …`,
/// the sums a clock keeps); further behind, the next tick is `t + period`. A period below the
/// spacing of floats at the tick cannot move it on: the next tick is then the first float after
/// `t` (at `t = ∞`, ∞: the clock has stopped). Returns `next` itself when it is already after
/// `t` (or `t` is NaN).
pub(super) fn advance(mut next: f64, period: f64, t: f64) -> f64 {
    if t - next > MAX_SKIPPED_TICKS * period {
        next = (t + period).max(t.next_up());
    }
    while next <= t {
        let after = next + period;
        if !(after > next) {
            return t.next_up();
        }
        next = after;
    }
    next
}

#[cfg(test)]
mod tests {
    use super::advance;

    #[test]
    fn ticks_are_the_running_sum_of_the_period() {
        let mut want = 0.0;
        for _ in 0..3 {
            want += 0.1;
        }
        assert_eq!(advance(0.0, 0.1, 0.25), want);
        assert_eq!(advance(0.5, 0.1, 0.25), 0.5, "a tick ahead is kept");
        // Exactly at a tick: the next one is after it.
        assert_eq!(advance(0.2, 0.1, 0.2), 0.2 + 0.1);
    }

    #[test]
    fn a_period_the_floats_cannot_resolve_does_not_stall() {
        // 1e-300 is far below the spacing of floats at 1 (2.2e-16): `next + period == next`.
        let t = 2.0;
        let next = advance(1.0, 1e-300, t);
        assert!(next > t && next <= t.next_up(), "{next}");
        // Far behind with a resolvable period: straight to the first tick after t.
        let next = advance(0.0, 1e-9, 1e3);
        assert_eq!(next, 1e3 + 1e-9);
        // A subnormal period far behind (1e-300 s is 1.8e8 of its periods): the jump.
        let p = f64::MIN_POSITIVE / 4.0;
        let next = advance(0.0, p, 1e-300);
        assert!(
            next > 1e-300 && next <= (1e-300 + p).max(1e-300f64.next_up()),
            "{next}"
        );
    }

    #[test]
    fn infinite_nan_and_negative_times_end() {
        // The last time there is: the clock stops at ∞ instead of counting towards it.
        assert_eq!(advance(0.0, 0.1, f64::INFINITY), f64::INFINITY);
        assert_eq!(advance(0.0, 1e300, f64::MAX), f64::INFINITY);
        // Before the first tick, and a time that is not a number: nothing moves.
        assert_eq!(advance(0.0, 0.1, -5.0), 0.0);
        assert_eq!(advance(0.3, 0.1, f64::NAN), 0.3);
        // A negative time (a warm-up before t = 0) ticks as any other.
        assert_eq!(advance(-1.0, 0.5, -0.75), -0.5);
    }
}
