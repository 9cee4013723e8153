//! Order and accuracy of the integrators on a harmonic oscillator with a known solution.

use super::*;

/// y'' = -y as a first-order system; exact solution (cos t, -sin t).
struct Oscillator;
impl OdeSystem for Oscillator {
    type Error = ();
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), ()> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    }
}

fn error_at_end(method: Method, t_end: f64) -> (f64, Stepper) {
    let mut s = Stepper::new(method, 0.0, &[1.0, 0.0], 1e-3);
    while s.t() < t_end {
        s.step(&mut Oscillator, t_end).unwrap();
    }
    (
        (s.y()[0] - t_end.cos())
            .abs()
            .max((s.y()[1] + t_end.sin()).abs()),
        s,
    )
}

#[test]
fn rk4_is_fourth_order() {
    let e1 = error_at_end(Method::Rk4 { h: 0.02 }, 10.0).0;
    let e2 = error_at_end(Method::Rk4 { h: 0.01 }, 10.0).0;
    let order = (e1 / e2).log2();
    assert!((order - 4.0).abs() < 0.15, "observed order {order}");
}

#[test]
fn dopri5_meets_its_tolerance_and_interpolates() {
    let (e, s) = error_at_end(
        Method::Dopri5 {
            rtol: 1e-10,
            atol: 1e-10,
        },
        10.0,
    );
    assert!(e < 1e-8, "end error {e}");
    assert!(s.stats().accepted > 10 && s.stats().accepted < 2000);
    // Dense output inside the last step.
    let mut out = [0.0; 2];
    let tm = 0.5 * (s.t_prev() + s.t());
    s.interpolate(tm, &mut out);
    assert!((out[0] - tm.cos()).abs() < 1e-8 && (out[1] + tm.sin()).abs() < 1e-8);
}

#[test]
fn dense_output_is_fourth_order_accurate_within_a_step() {
    // One large step; the continuous extension must stay O(h^5) locally.
    for (h, tol) in [(0.2, 2e-6), (0.1, 1e-7)] {
        let mut s = Stepper::new(
            Method::Dopri5 {
                rtol: 1.0,
                atol: 1.0,
            },
            0.0,
            &[1.0, 0.0],
            h,
        );
        s.step(&mut Oscillator, h).unwrap();
        let mut out = [0.0; 2];
        for k in 1..10 {
            let t = h * k as f64 / 10.0;
            s.interpolate(t, &mut out);
            assert!(
                (out[0] - t.cos()).abs() < tol,
                "h {h} t {t}: {}",
                (out[0] - t.cos()).abs()
            );
        }
    }
}

#[test]
fn rk4_hermite_interpolation_is_accurate() {
    let mut s = Stepper::new(Method::Rk4 { h: 0.05 }, 0.0, &[1.0, 0.0], 0.0);
    s.step(&mut Oscillator, 1.0).unwrap();
    s.step(&mut Oscillator, 1.0).unwrap();
    let mut out = [0.0; 2];
    s.interpolate(0.075, &mut out);
    assert!((out[0] - 0.075f64.cos()).abs() < 1e-6);
}

/// A lazy stop lands on `t_max` with the same state as an ordinary step and one evaluation
/// fewer, and its free interpolant is third order (local error O(h⁴): halving h divides the
/// midpoint error by about 16).
#[test]
fn rk4_lazy_stop_skips_the_end_evaluation_and_interpolates_to_third_order() {
    let run = |lazy: bool, h: f64| {
        let mut s = Stepper::new(Method::Rk4 { h }, 0.0, &[1.0, 0.0], 0.0);
        s.set_lazy_stop(lazy);
        s.step(&mut Oscillator, h).unwrap();
        s
    };
    let (a, b) = (run(false, 0.1), run(true, 0.1));
    assert_eq!(a.y(), b.y());
    assert_eq!(b.t(), 0.1);
    assert_eq!(a.stats().rhs_evals, b.stats().rhs_evals + 1);
    let mid_error = |h: f64| {
        let s = run(true, h);
        let mut out = [0.0; 2];
        s.interpolate(0.5 * h, &mut out);
        (out[0] - (0.5 * h).cos()).abs() + (out[1] + (0.5 * h).sin()).abs()
    };
    let (e1, e2) = (mid_error(0.2), mid_error(0.1));
    let ratio = e1 / e2;
    assert!(
        (12.0..20.0).contains(&ratio),
        "ratio {ratio} ({e1:e}, {e2:e})"
    );
    // Ends: exact at θ = 0 and θ = 1.
    let s = run(true, 0.1);
    let mut out = [0.0; 2];
    s.interpolate(0.1, &mut out);
    assert!((out[0] - s.y()[0]).abs() < 1e-15 && (out[1] - s.y()[1]).abs() < 1e-15);
}
