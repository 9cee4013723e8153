//! The safety filter: its barrier rows against finite differences of the margins, its program
//! against its own rows, the torque rows against the torques (41) it commands, and what it keeps.

use aiauv_control::filter::{FilterConfig, FilterState, RowKind, SafetyFilter};
use aiauv_control::{Controller, ControllerConfig, MarginId, Measurement, fixtures};
use aiauv_model::Chain;

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

fn state(s: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let f = |i: usize, a: f64| ((s * 5 + i * 3) as f64 * a).sin();
    let q = (0..8)
        .map(|i| fixtures::Q_DESIRED[i] + 0.4 * f(i, 0.9))
        .collect();
    let qdot = (0..8).map(|i| 0.7 * f(i, 1.7)).collect();
    let qdd = (0..8).map(|i| 2.0 * f(i, 2.3)).collect();
    (q, qdot, qdd)
}

/// `(c_h, ḣ, h)` of every row, read off the rows of filters with α = (0, 0), (1, 0), (1, 1):
/// `−b = c + (α₁ + α₂) ḣ + α₁α₂ h` (no offset, no w̄).
fn row_terms(
    w: &aiauv_control::BarrierWeights,
    q: &[f64],
    qdot: &[f64],
) -> (SafetyFilter, Vec<(f64, f64, f64)>) {
    let chain = Chain::paper();
    let mut pose = chain.new_pose();
    chain.pose_into(q, &mut pose);
    let zero = vec![0.0; 8];
    let st = FilterState {
        time: 0.0,
        q,
        qdot,
        offset: &zero,
        pose: &pose,
        base: None,
        thrust: &[],
        error: None,
    };
    let mut filters = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]].map(|alpha| {
        let mut cfg = FilterConfig::new(vec![fixtures::PHYSICAL_LIMIT; 8]);
        cfg.alpha = alpha;
        cfg.limit_alpha = alpha;
        cfg.max_alpha = 0.0;
        cfg.clearance = 0.0;
        SafetyFilter::new(cfg, w)
    });
    for f in &mut filters {
        f.apply(w, &zero, &st, None).unwrap();
    }
    let terms = (0..filters[0].rows().len())
        .map(|k| {
            let b: Vec<f64> = filters.iter().map(|f| -f.row(k).1).collect();
            let c = b[0];
            let hdot = b[1] - c;
            (c, hdot, b[2] - c - 2.0 * hdot)
        })
        .collect();
    let [f0, _, _] = filters;
    (f0, terms)
}

/// The paper's weights with capsule links of radius 0.085 m.
/// The paper's weights with one obstacle (weight 1, no pole: `β^o = 0`) watched by every link
/// of shape `shape`, the base at `(base_p, base_r)`.
fn watching(
    shape: aiauv_model::LinkShape,
    base_p: nalgebra::Vector3<f64>,
    base_r: nalgebra::Matrix3<f64>,
    obstacle: aiauv_model::geometry::Shape,
) -> aiauv_control::BarrierWeights {
    let mut w = fixtures::weights(1.0);
    w.model_mut().obstacles = aiauv_model::ObstacleBarrier {
        weights: vec![1.0],
        beta_o: vec![0.0; 8],
        links: (0..9).collect(),
        shape,
        radii: vec![0.085; 9],
    };
    w.context = aiauv_model::WorldContext {
        t: 0.0,
        base_p,
        base_r,
        obstacles: vec![obstacle],
    };
    w
}

fn capsule_weights() -> aiauv_control::BarrierWeights {
    let mut w = fixtures::weights(1.0);
    w.model_mut().collision = aiauv_model::SelfCollision::with_shape(
        &w.model.chain,
        &aiauv_model::SelfCollision::PAPER_PAIRS,
        aiauv_model::LinkShape::Capsule,
        &[0.085; 9],
    )
    .unwrap();
    w
}

/// Richardson-extrapolated central differences (steps 4e-3, 2e-3: O(d⁴)) of `margin` at 0:
/// `(h, ḣ, ḧ)`.
fn differences(margin: &mut dyn FnMut(f64) -> f64) -> (f64, f64, f64) {
    let h0 = margin(0.0);
    let mut diff = |d: f64| {
        let (hp, hm) = (margin(d), margin(-d));
        ((hp - hm) / (2.0 * d), (hp - 2.0 * h0 + hm) / (d * d))
    };
    let ((d1, e1), (d2, e2)) = (diff(4e-3), diff(2e-3));
    (h0, (4.0 * d2 - d1) / 3.0, (4.0 * e2 - e1) / 3.0)
}

/// Whether a closest-point parameter lies inside its segment.
fn inside(s: f64) -> bool {
    s > 0.0 && s < 1.0
}

/// h, ḣ and ḧ = a_h q̈ + c_h of every pair and joint row against central differences of the
/// margin along q(t) = q + q̇ t + ½ q̈ t², for the paper's spheres and for capsules (whose
/// closest points slide along the axes: a pair is compared where neither point crosses an end
/// of its segment within the differences' reach).
#[test]
fn barrier_rows_match_finite_differences() {
    let chain = Chain::paper();
    let mut pose = chain.new_pose();
    let mut worst = [0.0_f64; 3];
    let mut sliding = 0;
    for w in [fixtures::weights(1.0), capsule_weights()] {
        for s in 0..30 {
            let (q, qdot, qdd) = state(s);
            let (f, terms) = row_terms(&w, &q, &qdot);
            let at = |t: f64| -> Vec<f64> {
                (0..8)
                    .map(|i| q[i] + qdot[i] * t + 0.5 * qdd[i] * t * t)
                    .collect()
            };
            for (k, kind) in f.rows().iter().enumerate() {
                let mut margin = |t: f64| -> f64 {
                    let qt = at(t);
                    chain.pose_into(&qt, &mut pose);
                    match *kind {
                        RowKind::Barrier {
                            id: MarginId::Pair(p),
                            ..
                        } => {
                            let mut c = vec![0.0; 6];
                            w.model.collision.clearances(&pose, &mut c);
                            c[p]
                        }
                        RowKind::Barrier {
                            id: MarginId::Joint(i),
                            upper,
                        } => fixtures::PHYSICAL_LIMIT + if upper { -qt[i] } else { qt[i] },
                        _ => unreachable!(),
                    }
                };
                if !matches!(kind, RowKind::Barrier { .. }) {
                    continue;
                }
                if let RowKind::Barrier {
                    id: MarginId::Pair(p),
                    ..
                } = *kind
                {
                    let mut other = chain.new_pose();
                    let mut class = |t: f64| {
                        chain.pose_into(&at(t), &mut other);
                        let (a, b) = w.model.collision.closest_parameters(&other, p);
                        (inside(a), inside(b))
                    };
                    let c0 = class(0.0);
                    if class(-1e-2) != c0 || class(1e-2) != c0 {
                        continue;
                    }
                    sliding += usize::from(c0.0 || c0.1);
                }
                let (c, hdot, h) = terms[k];
                let a = f.row(k).0;
                let hdd = c + a.iter().zip(&qdd).map(|(x, y)| x * y).sum::<f64>();
                let (h0, d1, d2) = differences(&mut margin);
                worst[0] = worst[0].max((h - h0).abs());
                worst[1] = worst[1].max((hdot - d1).abs());
                worst[2] = worst[2].max((hdd - d2).abs());
            }
        }
    }
    // Every state has capsule pairs whose closest points slide.
    assert!(sliding >= 60, "{sliding}");
    // Measured: h 4.4e-16 (rounding), ḣ 1.2e-10 and ḧ 4.2e-10 (the extrapolated differences'
    // own error); tolerances ~25× above.
    assert!(
        worst[0] < 1e-14 && worst[1] < 3e-9 && worst[2] < 1e-8,
        "{worst:?}"
    );
}

/// Far from every barrier the filter returns u* exactly; near one, its input meets every row,
/// moves u* as little as the rows allow (KKT, checked by the QP's own tests), and needs no slack
/// when the rows are compatible.
#[test]
fn the_filter_changes_u_only_where_a_row_binds() {
    let w = fixtures::weights(1.0);
    let chain = Chain::paper();
    let mut pose = chain.new_pose();
    let zero = vec![0.0; 8];
    let mut f = SafetyFilter::new(FilterConfig::new(vec![fixtures::PHYSICAL_LIMIT; 8]), &w);
    // At the goal (joints 3 and 5 moved off their limits, where the paper's goal puts them), at
    // rest: every row slack.
    let mut q = fixtures::Q_DESIRED.to_vec();
    q[2] = 1.2;
    q[4] = 1.2;
    chain.pose_into(&q, &mut pose);
    let st = FilterState {
        time: 0.0,
        q: &q,
        qdot: &zero,
        offset: &zero,
        pose: &pose,
        base: None,
        thrust: &[],
        error: None,
    };
    let u_star: Vec<f64> = (0..8).map(|i| 0.1 * (i as f64 - 3.0)).collect();
    let u = f.apply(&w, &u_star, &st, None).unwrap().to_vec();
    assert_eq!(u, u_star);
    assert_eq!(f.report().active_rows, 0);
    // Joint 1 at 0.05 rad from its limit, moving towards it at 1 rad/s, pushed on by u*.
    let mut q = q.clone();
    q[0] = fixtures::PHYSICAL_LIMIT - 0.05;
    let mut qdot = zero.clone();
    qdot[0] = 1.0;
    chain.pose_into(&q, &mut pose);
    let st = FilterState {
        time: 0.0,
        q: &q,
        qdot: &qdot,
        offset: &zero,
        pose: &pose,
        base: None,
        thrust: &[],
        error: None,
    };
    let u_star = vec![5.0; 8];
    let u = f.apply(&w, &u_star, &st, None).unwrap().to_vec();
    // ḧ + 10 ḣ + 25 h ≥ 0 with h = 0.05, ḣ = −1: u_1 ≤ −10 + 1.25 = −8.75.
    assert!((u[0] - (-8.75)).abs() < 1e-12, "{}", u[0]);
    for (k, kind) in f.rows().iter().enumerate() {
        let (a, b) = f.row(k);
        if matches!(kind, RowKind::Barrier { .. }) {
            let au: f64 = a.iter().zip(&u).map(|(x, y)| x * y).sum();
            assert!(au >= b - 1e-12, "row {k} {kind:?}");
        }
    }
    assert_eq!(f.report().slack, [0.0; 3]);
    assert!(f.report().active_rows >= 1);
}

/// On the AIAUV with a torque limit the commanded torques (41) stay within it, and the
/// filtered update allocates nothing.
#[test]
fn torque_rows_keep_the_commanded_torques_within_their_limits() {
    let mut filter = FilterConfig::new(vec![fixtures::PHYSICAL_LIMIT; 8]);
    filter.torque_limit = Some(vec![30.0; 8]);
    let cfg = ControllerConfig {
        filter: Some(filter),
        ..fixtures::paper_case2(1e-3)
    };
    let mut c = Controller::new(cfg, &[]).unwrap();
    let mut free = Controller::new(fixtures::paper_case2(1e-3), &[]).unwrap();
    let (q, qdot) = (fixtures::Q_INITIAL, [0.0; 8]);
    let m = Measurement::joints(&q, &qdot);
    let unlimited = free.update(0.0, &m).unwrap().to_vec();
    assert!(unlimited.iter().any(|t| t.abs() > 100.0), "{unlimited:?}");
    let tau = c.update(0.0, &m).unwrap().to_vec();
    let report = c.filter().unwrap().report();
    // The exact penalty leaves no slack here (measured 0); each torque exceeds its limit by at
    // most the torque slack.
    assert_eq!(report.slack, [0.0; 3]);
    for t in &tau {
        assert!(t.abs() <= 30.0 + report.slack[2] + 1e-9, "{tau:?}");
    }
    assert!(report.change > 1.0 && report.active_rows > 0, "{report:?}");
    let n = test_support::count(|| {
        for k in 1..50 {
            c.update(k as f64 * 1e-3, &m).unwrap();
        }
    });
    assert_eq!(n, 0);
}

/// An obstacle moving at constant velocity: its shape at time t.
type Moving = dyn Fn(f64) -> aiauv_model::geometry::Shape;

/// The worst errors `(h, ḣ, ḧ)` of the rows of `obstacle` against every link of `shape`, on a
/// floating base that moves and accelerates (`ν̇_b = A q̈ + a + E δ` with arbitrary `A`, `a`, `E`
/// and thrust `δ`: the rows' thrust coefficients are checked with them), against
/// Richardson differences of the clearance along the motion (the base pose integrated from the
/// twist, RK4, 400 steps); and how many rows had a closest point sliding inside a segment. A row
/// whose closest points cross a segment's end within the differences' reach is not compared.
fn obstacle_row_errors(
    shape: aiauv_model::LinkShape,
    obstacle: &Moving,
    v_obstacle: nalgebra::Vector3<f64>,
) -> ([f64; 3], usize) {
    use aiauv_control::filter::BaseMotion;
    use aiauv_model::geometry::{
        Shape, closest_between_segments, closest_on_segment, link_contact,
    };
    use nalgebra::{Matrix3, Vector3};
    let skew = |w: &Vector3<f64>| Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0);
    let mut worst = [0.0_f64; 3];
    let mut sliding = 0;
    for s in 0..12 {
        let f = |i: usize, a: f64| ((s * 11 + i * 7) as f64 * a).sin();
        let (q, qdot, qdd) = state(s);
        let (v0, w0) = (
            Vector3::new(0.2 * f(1, 0.3), 0.1 * f(2, 0.4), -0.15 * f(3, 0.5)),
            Vector3::new(0.3 * f(4, 0.6), -0.2 * f(5, 0.7), 0.25 * f(6, 0.8)),
        );
        let acc_map: Vec<f64> = (0..48).map(|k| 0.3 * f(k, 1.1)).collect();
        let acc_bias: [f64; 6] = std::array::from_fn(|k| 0.5 * f(k + 50, 0.9));
        // Three thrusters as inputs: ν̇_b gains E δ.
        let thrust_map: Vec<f64> = (0..18).map(|k| 0.02 * f(k + 70, 1.3)).collect();
        let delta: Vec<f64> = (0..3).map(|k| 20.0 * f(k + 90, 0.7)).collect();
        let nudot: Vec<f64> = (0..6)
            .map(|r| {
                acc_bias[r]
                    + (0..8).map(|k| acc_map[r * 8 + k] * qdd[k]).sum::<f64>()
                    + (0..3)
                        .map(|k| thrust_map[r * 3 + k] * delta[k])
                        .sum::<f64>()
            })
            .collect();
        let (vd, wd) = (
            Vector3::new(nudot[0], nudot[1], nudot[2]),
            Vector3::new(nudot[3], nudot[4], nudot[5]),
        );
        let p0 = Vector3::new(0.1, -0.2, 0.05);
        let r0 = aiauv_model::dynamics::quat_to_matrix(&[0.9, 0.1 * f(7, 1.0), -0.2, 0.3]);
        let w = watching(shape, p0, r0, obstacle(0.0));
        // Base pose at t along the motion: Ṗ = R v, Ṙ = R [ω]×, v = v0 + v̇ t, ω = ω0 + ω̇ t.
        let base_at = |t: f64| {
            let steps = 400;
            let hstep = t / steps as f64;
            let (mut p, mut r) = (p0, r0);
            let rhs = |tt: f64, r: &Matrix3<f64>| (r * (v0 + vd * tt), r * skew(&(w0 + wd * tt)));
            for k in 0..steps {
                let tt = k as f64 * hstep;
                let (k1p, k1r) = rhs(tt, &r);
                let (k2p, k2r) = rhs(tt + 0.5 * hstep, &(r + k1r * (0.5 * hstep)));
                let (k3p, k3r) = rhs(tt + 0.5 * hstep, &(r + k2r * (0.5 * hstep)));
                let (k4p, k4r) = rhs(tt + hstep, &(r + k3r * hstep));
                p += (k1p + 2.0 * k2p + 2.0 * k3p + k4p) * (hstep / 6.0);
                r += (k1r + 2.0 * k2r + 2.0 * k3r + k4r) * (hstep / 6.0);
            }
            (p, r)
        };
        let chain = Chain::paper();
        let mut pose = chain.new_pose();
        chain.pose_into(&q, &mut pose);
        let zero = vec![0.0; 8];
        let vel = [v_obstacle];
        let base = BaseMotion {
            twist: [v0.x, v0.y, v0.z, w0.x, w0.y, w0.z],
            acc_map: &acc_map,
            acc_bias,
            thrust_map: &thrust_map,
            obstacle_velocity: &vel,
            obstacle_velocity_error: &[],
        };
        let st = FilterState {
            time: 0.0,
            q: &q,
            qdot: &qdot,
            offset: &zero,
            pose: &pose,
            base: Some(base),
            thrust: &[0.0; 3],
            error: None,
        };
        let mut filters = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]].map(|alpha| {
            let mut cfg = FilterConfig::new(vec![fixtures::PHYSICAL_LIMIT; 8]);
            cfg.alpha = alpha;
            cfg.limit_alpha = alpha;
            cfg.max_alpha = 0.0;
            cfg.clearance = 0.0;
            cfg.thrusters = Some(aiauv_control::filter::ThrusterInputs {
                max_force: vec![50.0; 3],
                weight: 0.01,
            });
            SafetyFilter::new(cfg, &w)
        });
        for fl in &mut filters {
            fl.apply(&w, &zero, &st, None).unwrap();
        }
        let mut pose_t = chain.new_pose();
        for (k, kind) in filters[0].rows().iter().enumerate() {
            let RowKind::Barrier {
                id: MarginId::Obstacle { link, .. },
                ..
            } = *kind
            else {
                continue;
            };
            // The link's core at t, and which closest-point parameters lie inside a segment.
            let mut core = |t: f64| {
                let qt: Vec<f64> = (0..8)
                    .map(|i| q[i] + qdot[i] * t + 0.5 * qdd[i] * t * t)
                    .collect();
                chain.pose_into(&qt, &mut pose_t);
                let (p, r) = base_at(t);
                let ctx = aiauv_model::WorldContext {
                    t,
                    base_p: p,
                    base_r: r,
                    obstacles: vec![obstacle(t)],
                };
                w.model.obstacles.link_core(&chain, &pose_t, &ctx, link)
            };
            let mut class = |t: f64| {
                let (ca, cb, _) = core(t);
                match obstacle(t) {
                    Shape::Sphere { centre, .. } => {
                        (inside(closest_on_segment(&centre, &ca, &cb)), false)
                    }
                    Shape::Capsule { a, b, .. } => {
                        let (x, y) = closest_between_segments(&ca, &cb, &a, &b);
                        (inside(x), inside(y))
                    }
                    // The end nearest the plane: which one.
                    Shape::HalfSpace { normal, .. } => (normal.dot(&(cb - ca)) > 0.0, false),
                }
            };
            let c0 = class(0.0);
            if class(-1e-2) != c0 || class(1e-2) != c0 {
                continue;
            }
            if !matches!(obstacle(0.0), Shape::HalfSpace { .. }) {
                sliding += usize::from(c0.0 || c0.1);
            }
            let b: Vec<f64> = filters.iter().map(|fl| -fl.row(k).1).collect();
            let (c, hdot) = (b[0], b[1] - b[0]);
            let h = b[2] - c - 2.0 * hdot;
            let a = filters[0].row(k).0;
            let hdd = c
                + a.iter().zip(&qdd).map(|(x, y)| x * y).sum::<f64>()
                + filters[0]
                    .thrust_row(k)
                    .iter()
                    .zip(&delta)
                    .map(|(x, y)| x * y)
                    .sum::<f64>();
            let (h0, d1, d2) = differences(&mut |t| {
                let (ca, cb, rad) = core(t);
                link_contact(&ca, &cb, rad, &obstacle(t)).clearance
            });
            worst[0] = worst[0].max((h - h0).abs());
            worst[1] = worst[1].max((hdot - d1).abs());
            worst[2] = worst[2].max((hdd - d2).abs());
        }
    }
    (worst, sliding)
}

/// The obstacle rows against differences of the clearance, for every link shape and obstacle
/// kind: a ball and a pipe (capsule) moving at constant velocity, a tilted seabed; sphere links
/// (the closest point is the centre) and capsule links (it slides along the axis, and along the
/// pipe's).
#[test]
fn obstacle_rows_match_finite_differences_on_a_moving_base() {
    use aiauv_model::LinkShape;
    use aiauv_model::geometry::Shape;
    use nalgebra::Vector3;
    let v = Vector3::new(0.1, -0.3, 0.2);
    let (centre, a, b) = (
        Vector3::new(0.6, 1.1, -0.4),
        Vector3::new(-0.4, 0.9, -0.5),
        Vector3::new(1.2, 0.7, -0.2),
    );
    let ball = move |t: f64| Shape::Sphere {
        centre: centre + v * t,
        radius: 0.1,
    };
    let pipe = move |t: f64| Shape::Capsule {
        a: a + v * t,
        b: b + v * t,
        radius: 0.05,
    };
    let seabed = |_: f64| Shape::HalfSpace {
        point: Vector3::new(0.0, 0.0, -0.9),
        normal: Vector3::new(0.2, -0.1, 1.0).normalize(),
    };
    let cases: [(&str, LinkShape, &Moving, Vector3<f64>); 6] = [
        ("sphere links, ball", LinkShape::Sphere, &ball, v),
        ("capsule links, ball", LinkShape::Capsule, &ball, v),
        ("sphere links, pipe", LinkShape::Sphere, &pipe, v),
        ("capsule links, pipe", LinkShape::Capsule, &pipe, v),
        (
            "sphere links, seabed",
            LinkShape::Sphere,
            &seabed,
            Vector3::zeros(),
        ),
        (
            "capsule links, seabed",
            LinkShape::Capsule,
            &seabed,
            Vector3::zeros(),
        ),
    ];
    for (name, shape, obstacle, vel) in cases {
        let (worst, sliding) = obstacle_row_errors(shape, obstacle, vel);
        // Measured: h ≤ 1.1e-15, ḣ ≤ 3.6e-10, ḧ ≤ 4.0e-9 (the differences' own error, largest
        // for capsule links against the pipe); without the sliding term ḧ is off by
        // 2.9 m/s² already for capsule links against the ball.
        assert!(
            worst[0] < 1e-14 && worst[1] < 3e-9 && worst[2] < 1e-8,
            "{name}: {worst:?}"
        );
        if shape == LinkShape::Capsule && !matches!(obstacle(0.0), Shape::HalfSpace { .. }) {
            // Measured: 19 (ball) and 102 (pipe) rows with a sliding closest point.
            assert!(sliding >= 10, "{name}: {sliding}");
        }
    }
}

/// The base's acceleration map `ν̇_b = A q̈ + a` is the base part of the forward dynamics (37)
/// under the torques that give q̈ (floating-base inverse dynamics), at a bent, moving state.
#[test]
fn base_acceleration_map_matches_the_forward_dynamics() {
    use aiauv_model::{Dynamics, Vehicle};
    let mut d = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
    let (q, qdot, qdd) = state(3);
    let mut zeta = vec![0.0; 14];
    for k in 0..6 {
        zeta[k] = 0.1 * ((k as f64) * 1.9).sin();
    }
    zeta[6..].copy_from_slice(&qdot);
    d.evaluate(&[0.9, 0.1, -0.3, 0.2], &q, &zeta);
    let (mut map, mut b) = (vec![0.0; 48], vec![0.0; 14 * 7]);
    let a =
        aiauv_control::filter::base_acceleration(&mut d, &[], &mut b, &mut map, &mut []).unwrap();
    let (mut tau_q, mut base_acc) = (vec![0.0; 8], vec![0.0; 6]);
    d.joint_torques_for(&qdd, &mut tau_q, &mut base_acc)
        .unwrap();
    let mut tau = vec![0.0; 14];
    tau[6..].copy_from_slice(&tau_q);
    let mut zdot = vec![0.0; 14];
    d.forward(&tau, &mut zdot).unwrap();
    let mut worst: f64 = 0.0;
    for r in 0..6 {
        let predicted = a[r] + (0..8).map(|k| map[r * 8 + k] * qdd[k]).sum::<f64>();
        worst = worst.max((predicted - zdot[r]).abs() / (1.0 + zdot[r].abs()));
    }
    for k in 0..8 {
        worst = worst.max((zdot[6 + k] - qdd[k]).abs() / (1.0 + qdd[k].abs()));
    }
    // Measured 3.1e-14 (two factorisations of the same M, relative).
    assert!(worst < 1e-12, "{worst:e}");
}

/// With the thrusters as inputs: the torques (41) are affine in the thrust, `τ = S v + τ₀ + T δ`
/// (against the torques themselves), and under those torques and that thrust the forward
/// dynamics give `q̈ = v` and the base `ν̇_b = A q̈ + a + E δ`, at a bent, moving state.
#[test]
fn thruster_maps_match_the_forward_dynamics() {
    use aiauv_model::{Dynamics, FeedbackLinearisation, Vehicle};
    let mut d = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
    let m = d.vehicle().thrusters.len();
    assert!(m > 0);
    let (q, qdot, qdd) = state(5);
    let mut zeta = vec![0.0; 14];
    for k in 0..6 {
        zeta[k] = 0.1 * ((k as f64) * 1.3).cos();
    }
    zeta[6..].copy_from_slice(&qdot);
    d.evaluate(&[0.8, -0.2, 0.3, 0.1], &q, &zeta);
    d.factorize().unwrap();
    let (mut map, mut b, mut e) = (vec![0.0; 48], vec![0.0; 14 * m], vec![0.0; 6 * m]);
    let a =
        aiauv_control::filter::base_acceleration(&mut d, &[], &mut b, &mut map, &mut e).unwrap();
    let mut fl = FeedbackLinearisation::new(&d);
    let (mut s, mut tau0, mut t) = (vec![0.0; 64], vec![0.0; 8], vec![0.0; 8 * m]);
    fl.affine_map(&mut d, &[], &mut s, &mut tau0).unwrap();
    fl.thrust_map(&mut d, &mut t);
    // T from the base's response (no solve) against T from M̂⁻¹B: measured 2e-14 (relative).
    let mut t2 = vec![0.0; 8 * m];
    aiauv_control::filter::thrust_torque_map(&b, &map, 8, &mut t2);
    let scale = t.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
    for (x, y) in t.iter().zip(&t2) {
        assert!((x - y).abs() <= 1e-12 * scale, "{x} vs {y}");
    }
    let delta: Vec<f64> = (0..m)
        .map(|k| 30.0 * ((k as f64) * 2.1 + 0.4).sin())
        .collect();
    let mut tau_q = vec![0.0; 8];
    fl.torques(&mut d, &qdd, &delta, &mut tau_q);
    let mut worst: f64 = 0.0;
    for i in 0..8 {
        let affine = tau0[i]
            + (0..8).map(|c| s[i * 8 + c] * qdd[c]).sum::<f64>()
            + (0..m).map(|k| t[i * m + k] * delta[k]).sum::<f64>();
        worst = worst.max((affine - tau_q[i]).abs() / (1.0 + tau_q[i].abs()));
    }
    d.thruster_matrix(&mut b);
    let mut tau = vec![0.0; 14];
    for r in 0..14 {
        tau[r] = if r >= 6 { tau_q[r - 6] } else { 0.0 }
            + (0..m).map(|k| b[r * m + k] * delta[k]).sum::<f64>();
    }
    let mut zdot = vec![0.0; 14];
    d.forward(&tau, &mut zdot).unwrap();
    for r in 0..6 {
        let predicted = a[r]
            + (0..8).map(|k| map[r * 8 + k] * qdd[k]).sum::<f64>()
            + (0..m).map(|k| e[r * m + k] * delta[k]).sum::<f64>();
        worst = worst.max((predicted - zdot[r]).abs() / (1.0 + zdot[r].abs()));
    }
    for k in 0..8 {
        worst = worst.max((zdot[6 + k] - qdd[k]).abs() / (1.0 + qdd[k].abs()));
    }
    // Thrust moves the base: E is not zero.
    assert!(e.iter().any(|v| v.abs() > 1e-3), "{e:?}");
    // Measured 1.2e-14 (factorisations of the same M, relative).
    assert!(worst < 1e-12, "{worst:e}");
}

/// With the thrusters as inputs and 4 obstacles close to the body: the command's thrust stays
/// within max_force, far from every row the thrust is the nominal one exactly, and the filtered
/// update allocates nothing.
#[test]
fn thruster_inputs_stay_within_their_limits_and_allocate_nothing() {
    use aiauv_control::ObstacleState;
    use aiauv_model::geometry::Shape;
    use nalgebra::Vector3;
    let build = |centre: f64| {
        let shapes: Vec<Shape> = (0..4)
            .map(|k| Shape::Sphere {
                centre: Vector3::new(0.3 * k as f64, centre, -0.2),
                radius: 0.08,
            })
            .collect();
        let cfg = fixtures::paper_case2_filtered(1e-3, &shapes, Some(20.0));
        let obstacles: Vec<ObstacleState> = shapes
            .iter()
            .map(|s| ObstacleState {
                shape: *s,
                velocity: Vector3::new(0.0, -0.3, 0.0),
                velocity_error: 0.0,
            })
            .collect();
        (Controller::new(cfg, &[]).unwrap(), obstacles)
    };
    let (q, qdot) = (fixtures::Q_INITIAL, [0.0; 8]);
    // Far: the balls 10 m away.
    let (mut far, obstacles) = build(10.0);
    let m = Measurement {
        obstacles: &obstacles,
        ..Measurement::joints(&q, &qdot)
    };
    far.update(0.0, &m).unwrap();
    assert!(far.thrust().iter().all(|f| *f == 0.0), "{:?}", far.thrust());
    // Near: the balls moving into the body; the thrusters push.
    let (mut near, obstacles) = build(0.35);
    let m = Measurement {
        obstacles: &obstacles,
        base_twist: [0.0, 0.1, 0.0, 0.0, 0.0, 0.0],
        ..Measurement::joints(&q, &qdot)
    };
    near.update(0.0, &m).unwrap();
    let thrust = near.thrust().to_vec();
    assert!(thrust.iter().any(|f| f.abs() > 1e-3), "{thrust:?}");
    assert!(thrust.iter().all(|f| f.abs() <= 20.0 + 1e-9), "{thrust:?}");
    let n = test_support::count(|| {
        for k in 1..50 {
            near.update(k as f64 * 1e-3, &m).unwrap();
        }
    });
    assert_eq!(n, 0);
}

/// Obstacles around the arm of case 2 at `q`: balls beside four link centres (some within
/// reach, some a metre off), a seabed below the vehicle and a pipe (a capsule, always built).
fn scene_around(q: &[f64], near: f64) -> Vec<aiauv_model::geometry::Shape> {
    use aiauv_model::geometry::Shape;
    use nalgebra::Vector3;
    let chain = Chain::paper();
    let mut pose = chain.new_pose();
    chain.pose_into(q, &mut pose);
    let mut shapes: Vec<Shape> = [2usize, 4, 6, 8]
        .iter()
        .enumerate()
        .map(|(k, &link)| Shape::Sphere {
            centre: pose.centres[link] + Vector3::new(0.0, 0.0, near + 0.4 * (k % 2) as f64),
            radius: 0.06,
        })
        .collect();
    shapes.push(Shape::HalfSpace {
        point: Vector3::new(0.0, 0.0, -0.45),
        normal: Vector3::new(0.0, 0.0, 1.0),
    });
    shapes.push(Shape::Capsule {
        a: Vector3::new(-1.0, 0.9, 0.3),
        b: Vector3::new(2.0, 0.9, 0.3),
        radius: 0.05,
    });
    shapes
}

/// The filtered updates of two controllers run side by side, one as built (the distance screen
/// and warm starts), the other with every row built and every QP solved cold (the path before
/// either): the same commands, thrust and filtered input to the QP's tolerance at every call,
/// on exact and robust rows (with braking), joints alone and with the thrusters, across states
/// where rows bind and where they do not. At every call each row of the full program holds at
/// the screened program's solution: no row that could bind was left out.
#[test]
fn the_screen_and_warm_starts_leave_the_commands_unchanged() {
    use aiauv_control::ObstacleState;
    use aiauv_control::filter::Uncertainty;
    use nalgebra::Vector3;
    let (mut deferred, mut binding, mut warm, mut calls, mut resolves) = (0, 0, 0, 0, 0);
    let (mut worst, mut tightest): (f64, f64) = (0.0, 0.0);
    for (case, (thrusters, robust, near, observer)) in [
        (false, false, 0.16, false),
        (true, false, 0.16, false),
        (false, true, 0.2, false),
        (true, true, 0.2, false),
        (true, true, 0.12, false),
        (true, true, 0.2, true),
    ]
    .into_iter()
    .enumerate()
    {
        let shapes = scene_around(&fixtures::Q_DESIRED, near);
        let mut cfg = fixtures::paper_case2_filtered(1e-3, &shapes, thrusters.then_some(50.0));
        if robust && let Some(f) = cfg.filter.as_mut() {
            f.uncertainty = Uncertainty::ratios([1.5, 2.5], [1.5, 2.5]);
            f.braking = Some(0.5);
            f.clearance = 0.005;
            // The disturbance observer beside the worst case (its rows only loosen: the
            // screen's bound of the worst case still shows a deferred row to hold).
            f.observer = observer.then_some(aiauv_control::filter::ObserverConfig {
                gain: 20.0,
                rate_bound: 20.0,
            });
        }
        let theta = if robust { 1.0 / 1.5 } else { 1.0 };
        let mut fast = Controller::new(cfg.clone(), &[]).unwrap();
        let mut slow = Controller::new(cfg, &[]).unwrap();
        if let Some(f) = slow.filter_mut() {
            f.set_screening(false);
            f.set_warm_start(false);
        }
        let obstacles: Vec<ObstacleState> = shapes
            .iter()
            .enumerate()
            .map(|(k, s)| ObstacleState {
                shape: *s,
                velocity: Vector3::new(0.1 * (k as f64 - 2.0), -0.2, 0.05 * k as f64),
                velocity_error: 0.0,
            })
            .collect();
        for step in 0..300 {
            let t = step as f64 * 1e-3;
            let s = step as f64 * 0.02 + case as f64;
            let q: Vec<f64> = (0..8)
                .map(|i| fixtures::Q_DESIRED[i] + 0.25 * (s + i as f64).sin())
                .collect();
            let qdot: Vec<f64> = (0..8)
                .map(|i| 0.6 * (1.3 * s + 2.0 * i as f64).cos())
                .collect();
            let m = Measurement {
                obstacles: &obstacles,
                base_twist: [0.05 * s.sin(), 0.02, -0.03, 0.04, -0.02 * s.cos(), 0.03],
                ..Measurement::joints(&q, &qdot)
            };
            let cf = fast.update(t, &m).unwrap().to_vec();
            let cs = slow.update(t, &m).unwrap().to_vec();
            let (ff, fs) = (fast.filter().unwrap(), slow.filter().unwrap());
            for (a, b) in cf
                .iter()
                .chain(fast.thrust())
                .chain(ff.input())
                .zip(cs.iter().chain(slow.thrust()).chain(fs.input()))
            {
                worst = worst.max((a - b).abs() / (1.0 + b.abs()));
            }
            // Every row of the full program at the screened solution.
            let (u, d) = (ff.input(), ff.thrust_change());
            for k in 0..fs.rows().len() {
                let (a, b) = fs.row(k);
                let t_row = fs.thrust_row(k);
                let y: f64 = a.iter().zip(u).map(|(x, y)| x * y).sum::<f64>()
                    + t_row.iter().zip(d).map(|(x, y)| x * y).sum::<f64>();
                let slack = fs.slacks()[k];
                // The screen's bound σ̲ ≤ θ₊ (y − b) (θ₊ = 1/μ₋), the rows it left out included.
                if let Some(sigma) = ff.screen_margin(k) {
                    assert!(
                        sigma <= theta * (y - b) + 1e-9 * (1.0 + b.abs()),
                        "case {case}, step {step}, row {k}: σ̲ = {sigma} > θ₊ (y − b) = {}",
                        theta * (y - b)
                    );
                    tightest = tightest.max(sigma / (theta * (y - b)));
                }
                assert!(
                    y + slack >= b - 1e-7 * (1.0 + b.abs()),
                    "case {case}, step {step}, row {k} ({:?}): {y} + {slack} < {b}",
                    fs.rows()[k]
                );
            }
            deferred += ff.rows().len() - ff.rows_built();
            binding += usize::from(fs.report().active_rows > 0);
            warm += usize::from(ff.warm_kept());
            resolves += ff.solves() - 1;
            calls += 1;
        }
        // The screened, warm path allocates nothing (robust rows, braking and the observer's
        // samples included).
        let (q, qdot) = (fixtures::Q_DESIRED, [0.3; 8]);
        let m = Measurement {
            obstacles: &obstacles,
            ..Measurement::joints(&q, &qdot)
        };
        let allocations = test_support::count(|| {
            for k in 0..20 {
                fast.update(0.3 + k as f64 * 1e-3, &m).unwrap();
            }
        });
        assert_eq!(allocations, 0, "case {case}");
    }
    eprintln!(
        "worst {worst:e}, σ̲/θ₊(y − b) ≤ {tightest}, {binding} of {calls} binding, \
         {deferred} deferred, {warm} warm kept, {resolves} re-solves"
    );
    // Measured 6.6e-14 (relative; where rows relax, both solve the same relaxed program cold,
    // with every row). 1341 of 1500 calls with a
    // row binding, 3.1 rows a call left out (these states jump, so the bound at the last input
    // is loose), 856 re-solves.
    assert!(
        worst < 1e-10,
        "screened and warm vs full and cold: {worst:e}"
    );
    // The bound is attained (to rounding) where the base's response alone moves the point.
    assert!(
        tightest > 0.0 && tightest <= 1.0 + 1e-12,
        "σ̲ / θ₊(y − b) at most {tightest}"
    );
    // The comparison means something: rows bind, rows are left out, warm starts are kept.
    assert!(
        binding * 2 > calls,
        "{binding} of {calls} calls with a row binding"
    );
    assert!(
        deferred > 2 * calls,
        "{deferred} rows deferred over {calls} calls"
    );
    assert!(
        warm * 5 > calls,
        "{warm} of {calls} warm starts kept ({resolves} re-solves)"
    );
}

/// One case of the obstacle-row tests: a link shape, a state `(q, q̇)`, its pose and an obstacle
/// centre.
type LinkCase = (
    aiauv_model::LinkShape,
    Vec<f64>,
    Vec<f64>,
    aiauv_model::ChainPose,
    nalgebra::Vector3<f64>,
);

/// The obstacle-row tests' cases: both link shapes at four states, each with its pose and an
/// obstacle centre beside link 3 + s.
fn beside_a_link(chain: &Chain) -> Vec<LinkCase> {
    let mut cases = Vec::new();
    for shape in [
        aiauv_model::LinkShape::Capsule,
        aiauv_model::LinkShape::Sphere,
    ] {
        for s in 0..4 {
            let (q, qdot, _) = state(s);
            let mut pose = chain.new_pose();
            chain.pose_into(&q, &mut pose);
            let centre =
                pose.origins[3 + s] + nalgebra::Vector3::new(0.05, 0.25, -0.1 + 0.05 * s as f64);
            cases.push((shape, q, qdot, pose, centre));
        }
    }
    cases
}

/// The obstacle rows `(link, a_h, b)` of a filter with α = `alpha`, no clearance and no α
/// raise, at `(q, q̇)` (pose `pose`), a fixed base twist and the one obstacle of `w` moving at
/// `v` with the velocity error bound `error`.
fn obstacle_rows(
    w: &aiauv_control::BarrierWeights,
    (q, qdot, pose): (&[f64], &[f64], &aiauv_model::ChainPose),
    alpha: [f64; 2],
    v: nalgebra::Vector3<f64>,
    error: f64,
) -> Vec<(usize, Vec<f64>, f64)> {
    let zero = vec![0.0; 8];
    let acc_map = vec![0.0; 48];
    let (vel, err) = ([v], [error]);
    let st = FilterState {
        q,
        qdot,
        offset: &zero,
        pose,
        base: Some(aiauv_control::filter::BaseMotion {
            twist: [0.02, -0.01, 0.03, 0.05, -0.02, 0.01],
            acc_map: &acc_map,
            acc_bias: [0.0; 6],
            thrust_map: &[],
            obstacle_velocity: &vel,
            obstacle_velocity_error: &err,
        }),
        thrust: &[],
        error: None,
        time: 0.0,
    };
    let mut cfg = FilterConfig::new(vec![fixtures::PHYSICAL_LIMIT; 8]);
    cfg.alpha = alpha;
    cfg.max_alpha = 0.0;
    cfg.clearance = 0.0;
    let mut f = SafetyFilter::new(cfg, w);
    f.apply(w, &zero, &st, None).unwrap();
    (0..f.rows().len())
        .filter_map(|k| match f.rows()[k] {
            RowKind::Barrier {
                id: MarginId::Obstacle { link, .. },
                ..
            } => Some((link, f.row(k).0.to_vec(), f.row(k).1)),
            _ => None,
        })
        .collect()
}
/// The velocity part of a tracked obstacle's inflation (`tracker::Estimate::inflation`) is the
/// row worst-cased over the normal velocity error: a ball grown by `ρ_v = T_v δ̄`,
/// `T_v = (α₁+α₂)/(α₁α₂)`, at its estimated velocity `v̂` gives every obstacle row the same
/// coefficients and the same bound as the ball of its own radius moving at `v̂ + δ̄ n` (`n` the
/// row's normal), for both link shapes. With `ρ_v` off by 1 % the bounds differ.
#[test]
fn the_velocity_inflation_is_the_row_at_the_worst_normal_velocity() {
    use aiauv_model::geometry::{Shape, link_contact};
    use nalgebra::{Matrix3, Vector3};
    let (alpha, delta) = ([5.0, 3.0], 0.07);
    let t_v = (alpha[0] + alpha[1]) / (alpha[0] * alpha[1]);
    let chain = Chain::paper();
    let v_hat = Vector3::new(0.05, -0.1, 0.02);
    let mut checked = 0;
    for (shape, q, qdot, pose, centre) in beside_a_link(&chain) {
        let weights = |radius: f64| {
            watching(
                shape,
                Vector3::zeros(),
                Matrix3::identity(),
                Shape::Sphere { centre, radius },
            )
        };
        let rows = |w: &aiauv_control::BarrierWeights, v: Vector3<f64>| {
            obstacle_rows(w, (&q, &qdot, &pose), alpha, v, 0.0)
        };
        let radius = 0.06;
        let grown = weights(radius + t_v * delta);
        let off = weights(radius + 1.01 * t_v * delta);
        let own = weights(radius);
        let inflated = rows(&grown, v_hat);
        let mis = rows(&off, v_hat);
        assert!(!inflated.is_empty());
        for ((l, a, b), (_, _, b_off)) in inflated.iter().zip(&mis) {
            let (ca, cb, r) = own
                .model
                .obstacles
                .link_core(&chain, &pose, &own.context, *l);
            let n = link_contact(&ca, &cb, r, &own.context.obstacles[0]).normal;
            let worst = rows(&own, v_hat + n * delta);
            let (_, a_w, b_w) = worst.iter().find(|r| r.0 == *l).unwrap();
            let scale = 1.0 + b.abs();
            assert!((b - b_w).abs() <= 1e-12 * scale, "link {l}: {b} vs {b_w}");
            for (x, y) in a.iter().zip(a_w) {
                assert!(
                    (x - y).abs() <= 1e-12 * (1.0 + x.abs()),
                    "link {l}: {x} vs {y}"
                );
            }
            // ρ_v 1 % too large lowers the row's bound by α₁α₂ · 0.01 ρ_v.
            let expect = alpha[0] * alpha[1] * 0.01 * t_v * delta;
            assert!(
                ((b_off - b) - expect).abs() < 1e-9,
                "{} vs {expect}",
                b_off - b
            );
            checked += 1;
        }
    }
    assert!(checked >= 8, "{checked} rows");
}

/// An obstacle's velocity error bound `δ̄` lowers each of its rows' turning term by
/// `‖∇κ_t‖δ̄` (`margins/obstacle.rs`): the row then holds for every true velocity `v̂ + δ` with
/// `δ` tangential, `‖δ‖ ≤ δ̄` (its bound `b` at least that of the row built with the true
/// velocity), and within `δ̄²/d` of the worst one (`d` the distance of the cores: the curvature
/// of the convex turning term is at most `1/d`), for sphere and capsule links, sphere and
/// capsule obstacles (one and two sliding parameters). The coefficients `a_h` do not change.
#[test]
fn the_velocity_error_bound_covers_every_tangential_velocity_in_its_ball() {
    use aiauv_model::geometry::{Shape, link_contact};
    use nalgebra::{Matrix3, Vector3};
    let chain = Chain::paper();
    let v_hat = Vector3::new(0.05, -0.1, 0.02);
    let delta = 0.08;
    let (mut checked, mut moved) = (0, 0.0f64);
    for (shape, q, qdot, pose, centre) in beside_a_link(&chain) {
        for obstacle in [
            Shape::Sphere {
                centre,
                radius: 0.06,
            },
            Shape::Capsule {
                a: centre - Vector3::new(0.0, 0.0, 0.3),
                b: centre + Vector3::new(0.1, 0.0, 0.3),
                radius: 0.05,
            },
        ] {
            let w = watching(shape, Vector3::zeros(), Matrix3::identity(), obstacle);
            let rows = |v: Vector3<f64>, error: f64| {
                obstacle_rows(
                    &w,
                    (&q, &qdot, &pose),
                    FilterConfig::DEFAULT_ALPHA,
                    v,
                    error,
                )
            };
            let bounded = rows(v_hat, delta);
            assert!(!bounded.is_empty());
            let exact = rows(v_hat, 0.0);
            for ((l, a, b), (_, a0, b0)) in bounded.iter().zip(&exact) {
                let (ca, cb, r) = w.model.obstacles.link_core(&chain, &pose, &w.context, *l);
                let c = link_contact(&ca, &cb, r, &w.context.obstacles[0]);
                let radius = match obstacle {
                    Shape::Sphere { radius, .. } | Shape::Capsule { radius, .. } => radius,
                    Shape::HalfSpace { .. } => unreachable!(),
                };
                let d = c.clearance + r + radius;
                let n = c.normal;
                let t1 = n.cross(&Vector3::new(0.3, 0.5, 0.8)).normalize();
                let t2 = n.cross(&t1);
                let true_b = |theta: f64, size: f64| {
                    let dv = (t1 * theta.cos() + t2 * theta.sin()) * size;
                    let got = rows(v_hat + dv, 0.0);
                    let (_, a_t, b_t) = got.iter().find(|x| x.0 == *l).unwrap().clone();
                    for (x, y) in a_t.iter().zip(a) {
                        assert!((x - y).abs() <= 1e-12 * (1.0 + x.abs()), "link {l}");
                    }
                    b_t
                };
                let scale = 1.0 + b.abs();
                let (mut worst, mut at) = (f64::NEG_INFINITY, 0.0);
                for k in 0..72 {
                    let theta = k as f64 * std::f64::consts::TAU / 72.0;
                    for size in [0.5 * delta, delta] {
                        let bt = true_b(theta, size);
                        assert!(bt <= b + 1e-12 * scale, "link {l}: {bt} above {b}");
                        if size == delta && bt > worst {
                            (worst, at) = (bt, theta);
                        }
                    }
                }
                // Refined to the worst direction (the true b is smooth in θ).
                let (mut lo, mut hi) = (at - 0.1, at + 0.1);
                for _ in 0..60 {
                    let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                    if true_b(m1, delta) < true_b(m2, delta) {
                        lo = m1;
                    } else {
                        hi = m2;
                    }
                }
                let worst = worst.max(true_b(0.5 * (lo + hi), delta));
                assert!(worst <= b + 1e-12 * scale, "link {l}");
                let gap = b - worst;
                assert!(
                    gap <= delta * delta / d + 1e-12 * scale,
                    "link {l}: {gap} past δ̄²/d = {}",
                    delta * delta / d
                );
                // The bound is not void: it moved the row (by ‖∇κ_t‖δ̄ > 0).
                assert!(*b > *b0, "link {l}: {b} against {b0}");
                assert_eq!(a, a0);
                moved = moved.max(b - b0);
                checked += 1;
            }
        }
    }
    assert!(checked >= 16, "{checked} rows");
    eprintln!("{checked} rows, the largest move of b {moved:.3e}");
}

/// The robust filter's counts in its report, each where it must be zero and where it cannot be:
/// joint 5 starts 0.05 rad from its limit (the rows of the pairs it moves close with it).
/// - `beyond_braking`: at rest, none. Closing at 3 rad/s, the limit row's braking distance
///   `9 / (2 · 0.5 · a)` stays under 0.05 rad for any capacity `a` > 180 rad/s², which 150 N·m
///   gives; at 10 rad/s it would need `a` > 2000 rad/s² (150 N·m on at most 0.075 kg·m²), and
///   the four links beyond joint 5 hold more inertia than that about it: the row is beyond.
/// - `no_capacity`: none under 150 N·m; with 1e-3 N·m the joints cannot brake a closing row.
/// - `observed_rows`: none without the observer, nor at its first call (no samples yet); with
///   it, rows take its form once it has 20 samples.
#[test]
fn the_braking_and_observer_counts_fire_where_they_must() {
    use aiauv_control::filter::{ObserverConfig, Uncertainty};
    let report = |torque: f64, observer: bool, qdot5: f64, calls: usize| {
        let mut cfg = fixtures::paper_case2_filtered(1e-2, &[], Some(50.0));
        let f = cfg.filter.as_mut().unwrap();
        f.uncertainty = Uncertainty::ratios([1.5, 2.5], [1.5, 2.5]);
        f.braking = Some(0.5);
        f.torque_limit = Some(vec![torque; 8]);
        f.observer = observer.then_some(ObserverConfig {
            gain: 20.0,
            rate_bound: 20.0,
        });
        let mut c = Controller::new(cfg, &[]).unwrap();
        let mut q = fixtures::Q_DESIRED;
        q[4] = fixtures::PHYSICAL_LIMIT - 0.05;
        let mut qdot = [0.0; 8];
        qdot[4] = qdot5;
        let mut last = None;
        for k in 0..calls {
            c.update(k as f64 * 1e-2, &Measurement::joints(&q, &qdot))
                .unwrap();
            last = Some(c.filter().unwrap().report());
        }
        last.unwrap()
    };
    let counts = |torque, observer, qdot5, calls| {
        let r = report(torque, observer, qdot5, calls);
        (r.beyond_braking, r.no_capacity, r.observed_rows)
    };
    assert_eq!(counts(150.0, false, 0.0, 1), (0, 0, 0));
    assert_eq!(counts(150.0, false, 3.0, 1), (0, 0, 0));
    let (beyond, _, _) = counts(150.0, false, 10.0, 1);
    assert!(
        beyond >= 1,
        "closing at 10 rad/s: {beyond} rows beyond braking"
    );
    let (_, none, _) = counts(1e-3, false, 3.0, 1);
    assert!(none >= 1, "1e-3 N·m: {none} rows without capacity");
    assert_eq!(counts(150.0, true, 1.0, 1).2, 0);
    assert_eq!(counts(150.0, false, 1.0, 20).2, 0);
    let (_, _, observed) = counts(150.0, true, 1.0, 20);
    assert!(observed >= 1, "the observer's form kept in {observed} rows");
}
