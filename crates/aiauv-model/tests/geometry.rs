//! Obstacle distances against brute-force sampling of the shapes.

use aiauv_model::geometry::{
    Motion, Obstacle, Shape, ShapeKind, ShapeParams, Turning, closest_between_segments,
    link_contact,
};
use nalgebra::Vector3;
use proptest::prelude::*;

fn v3(a: f64, b: f64, c: f64) -> Vector3<f64> {
    Vector3::new(a, b, c)
}

fn sample_segment(a: &Vector3<f64>, b: &Vector3<f64>, k: usize) -> Vec<Vector3<f64>> {
    (0..=k)
        .map(|i| a + (b - a) * (i as f64 / k as f64))
        .collect()
}

type Segments = (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// Two segments: general, parallel (the second a shifted, scaled copy of the first, possibly
/// reversed), or degenerate (one or both reduced to a point).
fn segment_pair() -> impl Strategy<Value = Segments> {
    let p = || prop::array::uniform3(-1.0..1.0f64).prop_map(Vector3::from);
    let general = (p(), p(), p(), p());
    let parallel = (p(), p(), p(), -1.5..1.5f64).prop_map(|(a, b, off, k)| {
        let d = (b - a) * k;
        (a, b, a + off * 0.5, a + off * 0.5 + d)
    });
    let one_point = (p(), p(), p()).prop_map(|(a, b, c)| (a, b, c, c));
    let both_points = (p(), p()).prop_map(|(a, c)| (a, a, c, c));
    prop_oneof![3 => general, 2 => parallel, 1 => one_point, 1 => both_points]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Segment–segment distance against a fine sampling of both segments: general pairs,
    /// parallel and anti-parallel pairs (overlapping or not), one or both segments a point.
    #[test]
    fn segment_distance_matches_sampling(seg in segment_pair()) {
        let (p1, q1, p2, q2) = seg;
        let (s, t) = closest_between_segments(&p1, &q1, &p2, &q2);
        let d = ((p1 + (q1 - p1) * s) - (p2 + (q2 - p2) * t)).norm();
        let (a, b) = (sample_segment(&p1, &q1, 400), sample_segment(&p2, &q2, 400));
        let brute = a.iter().flat_map(|x| b.iter().map(move |y| (x - y).norm())).fold(f64::INFINITY, f64::min);
        prop_assert!(d <= brute + 1e-12, "closest pair {d} worse than sampled {brute}");
        prop_assert!(brute - d < 2.0 * 3.5 / 400.0, "sampled {brute} far above {d}");
    }

    /// Capsule link against every obstacle kind: clearance equals the sampled surface distance.
    #[test]
    fn capsule_clearances_match_sampling(c in proptest::collection::vec(-1.0f64..1.0, 12), r in 0.01f64..0.2, rr in 0.01f64..0.3) {
        let (a, b) = (v3(c[0], c[1], c[2]), v3(c[3], c[4], c[5]));
        let link = sample_segment(&a, &b, 2000);
        let cases = [
            Shape::Sphere { centre: v3(c[6], c[7], c[8]) * 2.0, radius: rr },
            Shape::Capsule { a: v3(c[6], c[7], c[8]) * 2.0, b: v3(c[9], c[10], c[11]) * 2.0, radius: rr },
            Shape::HalfSpace { point: v3(0.0, 0.0, c[6] - 1.5), normal: v3(c[9], c[10], 1.5).normalize() },
        ];
        // Each closest point lies within half a sample spacing of a sample, so the sampled distance
        // exceeds the true one by at most the sum of the half spacings.
        let h_link = (b - a).norm() / 2000.0;
        for shape in cases {
            let got = link_contact(&a, &b, r, &shape).clearance;
            let (brute, tol) = match shape {
                Shape::Sphere { centre, radius } => (
                    link.iter().map(|p| (p - centre).norm()).fold(f64::INFINITY, f64::min) - r - radius,
                    0.5 * h_link,
                ),
                Shape::Capsule { a: c0, b: c1, radius } => {
                    let obs = sample_segment(&c0, &c1, 2000);
                    let mut m = f64::INFINITY;
                    for p in link.iter().step_by(4) {
                        for q in obs.iter().step_by(4) {
                            m = m.min((p - q).norm());
                        }
                    }
                    (m - r - radius, 0.5 * 4.0 * (h_link + (c1 - c0).norm() / 2000.0))
                }
                // Linear along the segment: the minimum is at a sampled end point.
                Shape::HalfSpace { point, normal } => (
                    link.iter().map(|p| normal.dot(&(p - point))).fold(f64::INFINITY, f64::min) - r,
                    0.0,
                ),
            };
            prop_assert!(brute - got <= tol + 1e-9, "{shape:?}: {got} vs sampled {brute} (tolerance {tol})");
            prop_assert!(got <= brute + 1e-12);
        }
    }

    /// The contact normal is the gradient of the clearance with respect to the link's closest point.
    #[test]
    fn contact_normal_is_the_gradient(c in proptest::collection::vec(-1.0f64..1.0, 9)) {
        let (a, b) = (v3(c[0], c[1], c[2]), v3(c[3], c[4], c[5]));
        let shape = Shape::Sphere { centre: v3(c[6], c[7], c[8]) * 3.0, radius: 0.1 };
        let k = link_contact(&a, &b, 0.05, &shape);
        let h = 1e-6;
        for dir in [Vector3::x(), Vector3::y(), Vector3::z()] {
            let shifted = link_contact(&(a + dir * h), &(b + dir * h), 0.05, &shape).clearance;
            let back = link_contact(&(a - dir * h), &(b - dir * h), 0.05, &shape).clearance;
            prop_assert!(((shifted - back) / (2.0 * h) - k.normal.dot(&dir)).abs() < 1e-5);
        }
    }
}

#[test]
fn motions() {
    let o = Obstacle {
        name: "ball".into(),
        shape: Shape::Sphere {
            centre: v3(1.0, 0.0, 0.0),
            radius: 0.2,
        },
        motion: Motion::Waypoints(vec![
            (0.0, v3(0.0, 0.0, 0.0)),
            (2.0, v3(0.0, 2.0, 0.0)),
            (4.0, v3(0.0, 2.0, 2.0)),
        ]),
    };
    let centre = |t: f64| match o.at(t) {
        Shape::Sphere { centre, .. } => centre,
        _ => unreachable!(),
    };
    assert!((centre(1.0) - v3(1.0, 1.0, 0.0)).norm() < 1e-15);
    assert!((centre(3.0) - v3(1.0, 2.0, 1.0)).norm() < 1e-15);
    assert!((centre(10.0) - v3(1.0, 2.0, 2.0)).norm() < 1e-15);
    assert!((centre(-1.0) - v3(1.0, 0.0, 0.0)).norm() < 1e-15);
    let p = Motion::Periodic {
        amplitude: v3(0.0, 0.5, 0.0),
        period: 4.0,
        phase: 0.0,
    };
    assert!((p.offset(1.0) - v3(0.0, 0.5, 0.0)).norm() < 1e-15);
    assert!(
        (Motion::ConstantVelocity(v3(0.1, 0.0, 0.0)).offset(3.0) - v3(0.3, 0.0, 0.0)).norm()
            < 1e-15
    );
}

/// A vector of three components in a box.
fn vec3(r: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-r..r).prop_map(Vector3::from)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Every motion against its closed form, and its velocity against a central difference of
    /// its offset: constant velocity `v t`; periodic `A sin(2π t / T + φ)` with a non-zero phase
    /// (a phase of the wrong sign moves the offset by `2 A cos(2πt/T) sin φ`), velocity
    /// `A (2π/T) cos(2π t / T + φ)`; waypoints interpolated linearly between times, held before
    /// the first and after the last, velocity one-sided at a waypoint. Measured: offsets exact to
    /// 4e-16, differences of the offsets 3e-10 (step 1e-5); tolerances 1e-14 and 1e-8.
    #[test]
    fn motions_match_their_closed_forms(
        v in vec3(2.0),
        amp in vec3(1.0),
        period in 0.5..20.0f64,
        phase in prop_oneof![Just(std::f64::consts::FRAC_PI_2), Just(-1.0), 0.1..6.0f64],
        t in -5.0..30.0f64,
        times in prop::collection::vec(0.1..5.0f64, 1..5),
        offsets in prop::collection::vec(vec3(1.0), 5),
    ) {
        let cv = Motion::ConstantVelocity(v);
        prop_assert!((cv.offset(t) - v * t).norm() <= 1e-14 * (1.0 + (v * t).norm()));
        prop_assert_eq!(cv.velocity(t), v);

        let per = Motion::Periodic { amplitude: amp, period, phase };
        let w = 2.0 * std::f64::consts::PI / period;
        // The argument carries the rounding of w t (up to ~200 rad here).
        let arg_tol = 1e-15 * (1.0 + (w * t).abs()) * (1.0 + amp.norm()) * (1.0 + w);
        let want = amp * (w * t + phase).sin();
        prop_assert!((per.offset(t) - want).norm() <= arg_tol, "{} vs {}", per.offset(t), want);
        let want_v = amp * (w * (w * t + phase).cos());
        prop_assert!((per.velocity(t) - want_v).norm() <= arg_tol);
        let h = 1e-5;
        let fd = (per.offset(t + h) - per.offset(t - h)) / (2.0 * h);
        prop_assert!((fd - per.velocity(t)).norm() <= 1e-8 * (1.0 + want_v.norm()));

        // Waypoints at increasing times from 0.
        let mut tk = 0.0;
        let wp: Vec<(f64, Vector3<f64>)> = times
            .iter()
            .zip(&offsets)
            .map(|(dt, o)| {
                let p = (tk, *o);
                tk += dt;
                p
            })
            .collect();
        let m = Motion::Waypoints(wp.clone());
        let (first, last) = (wp[0], wp[wp.len() - 1]);
        let (want, want_v) = if t < first.0 {
            (first.1, Vector3::zeros())
        } else if t >= last.0 {
            (last.1, Vector3::zeros())
        } else {
            let k = wp.iter().rposition(|(s, _)| *s <= t).unwrap();
            let ((t0, p0), (t1, p1)) = (wp[k], wp[k + 1]);
            (p0 + (p1 - p0) * ((t - t0) / (t1 - t0)), (p1 - p0) / (t1 - t0))
        };
        prop_assert!((m.offset(t) - want).norm() <= 1e-14, "{} vs {}", m.offset(t), want);
        prop_assert!((m.velocity(t) - want_v).norm() <= 1e-12 * (1.0 + want_v.norm()));
        // At a waypoint inside the span the velocity is that of the segment starting there.
        if wp.len() >= 3 {
            let ((t1, p1), (t2, p2)) = (wp[1], wp[2]);
            prop_assert!((m.velocity(t1) - (p2 - p1) / (t2 - t1)).norm() <= 1e-12 * (1.0 + (p2 - p1).norm() / (t2 - t1)));
            prop_assert!((m.offset(t1) - p1).norm() <= 1e-15);
        }
    }
}

/// A link segment and one shape of each kind about it.
fn shapes_near(c: &[f64], rr: f64) -> [Shape; 3] {
    [
        Shape::Sphere {
            centre: v3(c[6], c[7], c[8]) * 2.0,
            radius: rr,
        },
        Shape::Capsule {
            a: v3(c[6], c[7], c[8]) * 2.0,
            b: v3(c[9], c[10], c[11]) * 2.0,
            radius: rr,
        },
        Shape::HalfSpace {
            point: v3(0.0, 0.0, c[6] - 1.5),
            normal: v3(c[9], c[10], 1.5).normalize(),
        },
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// What the filter's curvature term reads of each shape ([`Shape::turning`]): a half-space's
    /// normal is fixed; otherwise `d` is the distance between the two cores (against a sampling
    /// of both), `s` places the link's closest point (its distance to the core is `d`), and a
    /// capsule's free axis is its own axis exactly when its closest point is inside it.
    #[test]
    fn turning_reads_the_cores(c in proptest::collection::vec(-1.0f64..1.0, 12), r in 0.01f64..0.2, rr in 0.01f64..0.3) {
        let (a, b) = (v3(c[0], c[1], c[2]), v3(c[3], c[4], c[5]));
        let link = sample_segment(&a, &b, 1000);
        for shape in shapes_near(&c, rr) {
            let contact = shape.contact(&a, &b, r);
            let turning = shape.turning(&a, &b, r, &contact);
            let core: Vec<Vector3<f64>> = match shape {
                Shape::HalfSpace { .. } => {
                    prop_assert_eq!(turning, Turning::Fixed);
                    continue;
                }
                Shape::Sphere { centre, .. } => vec![centre],
                Shape::Capsule { a: c0, b: c1, .. } => sample_segment(&c0, &c1, 1000),
            };
            let Turning::About { d, s, free } = turning else {
                return Err(TestCaseError::fail(format!("{shape:?} has a fixed normal")));
            };
            let brute = link.iter().flat_map(|p| core.iter().map(move |q| (p - q).norm())).fold(f64::INFINITY, f64::min);
            // Each closest point is within half a spacing of a sample of its segment.
            let spacing = 0.5 * ((b - a).norm() + (core[0] - core[core.len() - 1]).norm()) / 1000.0;
            prop_assert!(d <= brute + 1e-12 && brute - d <= spacing, "d = {d}, sampled {brute}");
            let p = a + (b - a) * s;
            let from_p = core.iter().map(|q| (p - q).norm()).fold(f64::INFINITY, f64::min);
            prop_assert!((from_p - d).abs() <= spacing + 1e-12, "the point at s is {from_p} from the core, d = {d}");
            if let Shape::Capsule { a: c0, b: c1, .. } = shape {
                let (_, t) = closest_between_segments(&a, &b, &c0, &c1);
                prop_assert_eq!(free, (t > 0.0 && t < 1.0).then(|| c0 - c1));
                prop_assert!(shape.slides());
            } else {
                prop_assert_eq!(free, None);
                prop_assert!(!shape.slides());
            }
        }
    }

    /// A rigid motion of the shape and the link together keeps their clearance
    /// ([`Shape::moved`]), and the shape's own dimensions: measured to ~1e-15, held to 1e-12.
    #[test]
    fn a_rigid_motion_keeps_every_clearance(
        c in proptest::collection::vec(-1.0f64..1.0, 12),
        axis in vec3(1.0),
        angle in -3.0..3.0f64,
        shift in vec3(5.0),
        r in 0.01f64..0.2,
    ) {
        let rot = nalgebra::Rotation3::new(axis * angle);
        let map = |x: Vector3<f64>| rot * x + shift;
        let (a, b) = (v3(c[0], c[1], c[2]), v3(c[3], c[4], c[5]));
        for shape in shapes_near(&c, 0.1) {
            let moved = shape.moved(map, |n| rot * n);
            prop_assert_eq!(moved.kind(), shape.kind());
            prop_assert_eq!(moved.radius(), shape.radius());
            prop_assert!((moved.axis() - rot * shape.axis()).norm() <= 1e-12);
            prop_assert!((moved.reference_point() - map(shape.reference_point())).norm() <= 1e-12);
            let before = shape.contact(&a, &b, r).clearance;
            let after = moved.contact(&map(a), &map(b), r).clearance;
            prop_assert!((before - after).abs() <= 1e-12, "{before} then {after}");
        }
    }

    /// A tracked estimate moves the shape's centre to it and grows its radius
    /// ([`Shape::recentred`]), keeping a capsule's axis; a half-space has no centre.
    #[test]
    fn recentring_moves_the_centre_and_grows_the_radius(
        c in proptest::collection::vec(-1.0f64..1.0, 12),
        to in vec3(3.0),
        grow in 0.0..0.5f64,
    ) {
        for shape in shapes_near(&c, 0.1) {
            let seen = shape.recentred(to, grow);
            match shape.centre() {
                None => prop_assert_eq!(seen, shape),
                Some(_) => {
                    prop_assert!((seen.centre().unwrap() - to).norm() <= 1e-14);
                    prop_assert_eq!(seen.radius(), shape.radius() + grow);
                    prop_assert!((seen.axis() - shape.axis()).norm() <= 1e-14);
                }
            }
        }
    }

    /// The C ABI's layout gives each shape back ([`Shape::params`], [`Shape::from_params`]): a
    /// half-space's normal, already unit, to a rounding (1e-15).
    #[test]
    fn the_c_layout_gives_every_shape_back(c in proptest::collection::vec(-1.0f64..1.0, 12)) {
        for shape in shapes_near(&c, 0.1) {
            let p = shape.params();
            prop_assert_eq!(p.kind, shape.kind());
            prop_assert_eq!(ShapeKind::from_code(p.kind.code()), Some(shape.kind()));
            let back = Shape::from_params(&p).unwrap();
            prop_assert_eq!(back.reference_point(), shape.reference_point());
            prop_assert_eq!(back.radius(), shape.radius());
            prop_assert!((back.axis() - shape.axis()).norm() <= 1e-15);
            prop_assert_eq!(back.kind(), shape.kind());
        }
    }
}

#[test]
fn bad_c_layouts_are_refused_with_the_value() {
    let p = |kind, b: Vector3<f64>, radius| ShapeParams {
        kind,
        a: Vector3::zeros(),
        b,
        radius,
    };
    for (params, value) in [
        (p(ShapeKind::Sphere, Vector3::zeros(), -0.1), -0.1),
        (
            p(ShapeKind::Capsule, Vector3::x(), f64::INFINITY),
            f64::INFINITY,
        ),
        (p(ShapeKind::HalfSpace, Vector3::z() * 1e-13, 0.0), 1e-13),
    ] {
        let bad = Shape::from_params(&params).unwrap_err();
        assert_eq!(bad.value, value, "{params:?}: {}", bad.why);
    }
    // A half-space's radius is unused: any value is accepted.
    assert!(Shape::from_params(&p(ShapeKind::HalfSpace, Vector3::z(), f64::NAN)).is_ok());
    // A normal not of unit length is normalised: (0, 3, 4) is the direction (0, 0.6, 0.8).
    let tilted = Shape::from_params(&p(ShapeKind::HalfSpace, Vector3::new(0.0, 3.0, 4.0), 0.0));
    assert_eq!(tilted.unwrap().axis(), Vector3::new(0.0, 0.6, 0.8));
}
