//! Random scenes and the comparison of methods: seeded, clear at start and goal, deterministic.

use aiauv_sim::{FilterSpec, ShapeSpec, prepare};
use aiauv_study::compare::{
    AvoidMethod, CompareRun, MARGIN_TOLERANCE, aggregate, compare, compare_template, parse_runs,
    runs_csv,
};
use aiauv_study::scenes::random_scene;

#[test]
fn scenes_are_seeded_and_clear_at_start_and_goal() {
    let t = compare_template();
    let mut kinds = [0usize; 3];
    for k in 0..30 {
        let a = random_scene(&t, 7, k).unwrap();
        assert_eq!(
            a,
            random_scene(&t, 7, k).unwrap(),
            "scene {k} not reproducible"
        );
        assert_ne!(a.obstacles, random_scene(&t, 8, k).unwrap().obstacles);
        // prepare refuses an obstacle overlapping the start or the goal.
        prepare(&a).unwrap();
        assert!(!a.obstacles.is_empty());
        for o in &a.obstacles {
            kinds[match o.shape {
                ShapeSpec::Sphere { .. } => 0,
                ShapeSpec::Capsule { .. } => 1,
                ShapeSpec::HalfSpace { .. } => 2,
            }] += 1;
        }
    }
    assert!(kinds.iter().all(|k| *k > 0), "{kinds:?}");
}

fn without_times(r: Vec<CompareRun>) -> Vec<CompareRun> {
    r.iter().map(CompareRun::without_time).collect()
}

/// Scene streams are independent: no two scenes of a seed share an obstacle (with one stream
/// shifted from the next, seed 9001's scene 8 was its scene 2 without the first obstacle, and 34
/// of seed 1's first 200 scenes shared one).
#[test]
fn no_two_scenes_of_a_seed_share_an_obstacle() {
    let t = compare_template();
    for (seed, count) in [(1, 200), (9001, 40)] {
        let scenes: Vec<_> = (0..count)
            .map(|k| random_scene(&t, seed, k).unwrap())
            .collect();
        for (j, a) in scenes.iter().enumerate() {
            for (k, b) in scenes.iter().enumerate().skip(j + 1) {
                for o in &a.obstacles {
                    assert!(
                        !b.obstacles
                            .iter()
                            .any(|p| p.shape == o.shape && p.motion == o.motion),
                        "seed {seed}: scenes {j} and {k} share {o:?}"
                    );
                }
            }
        }
    }
}

/// `runs.csv` (and the journal, which holds the same records) reads back to the same runs, bit
/// for bit: what makes a resumed comparison equal an uninterrupted one.
#[test]
fn the_runs_table_reads_back_exactly() {
    let t = compare_template();
    let mut runs = compare(&t, &FilterSpec::default(), 1, 4, 0).unwrap();
    assert_eq!(runs.len(), AvoidMethod::ALL.len() - 1);
    // Awkward numbers and texts too: the shortest round-trip forms, quotes and commas.
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    for r in &mut runs {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        r.wall_time_s = f64::from_bits((x >> 2) | 0x3000_0000_0000_0000);
        r.effort = Some(1.0 / 3.0 + r.scene as f64);
        r.reason = Some("a \"quoted\", comma".into());
    }
    let back = parse_runs(&runs_csv(&runs)).unwrap();
    assert_eq!(back, runs);
    for (a, b) in back.iter().zip(&runs) {
        assert_eq!(a.wall_time_s.to_bits(), b.wall_time_s.to_bits());
    }
}

/// The comparison gives the same runs whatever the threads do, in (scene, method) order, and
/// its table counts them.
#[test]
fn comparison_is_deterministic_and_counted() {
    let t = compare_template();
    let f = FilterSpec::default();
    let a = without_times(compare(&t, &f, 3, 5, 0).unwrap());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = without_times(pool.install(|| compare(&t, &f, 3, 5, 0).unwrap()));
    assert_eq!(a, b);
    assert_eq!(a.len(), 3 * (AvoidMethod::ALL.len() - 1));
    assert!(a.iter().all(|r| r.method != AvoidMethod::Predicted));
    let rows = aggregate(&a);
    assert_eq!(rows.len(), AvoidMethod::ALL.len() - 1);
    for row in &rows {
        let mine: Vec<&CompareRun> = a.iter().filter(|r| r.method == row.method).collect();
        let free = mine.iter().filter(|r| r.collision_free).count();
        assert_eq!(row.collision_free.value, free as f64 / 3.0);
        let safe = mine.iter().filter(|r| r.safe).count();
        assert_eq!(row.safe.value, safe as f64 / 3.0);
        let worst = mine.iter().filter_map(|r| r.min_clearance).reduce(f64::min);
        assert_eq!(row.worst_clearance, worst);
        // Safe requires the margin: a closest approach of at least d_safe − 1 mm.
        for r in &mine {
            assert_eq!(
                r.kept_margin,
                r.min_clearance
                    .is_some_and(|c| c >= f.clearance - MARGIN_TOLERANCE)
            );
            assert!(!r.safe || (r.kept_margin && r.collision_free && !r.saturated));
        }
        let kept = mine.iter().filter(|r| r.kept_margin).count();
        assert_eq!(row.kept_margin.count, kept);
        assert!(row.kept_margin.low <= row.kept_margin.value);
    }
}

mod families {
    use aiauv_sim::{MotionSpec, ShapeSpec, prepare};
    use aiauv_study::compare::compare_template;
    use aiauv_study::scenes::{
        START_CLEARANCE, SceneFamily, family_scene, least_clearance, random_scene,
    };

    const SCENES: u64 = 12;

    /// Every family: seeded, valid, the start at least `START_CLEARANCE` clear, its name in the
    /// scene's name, and no scene shared with another family of the same seed.
    #[test]
    fn every_family_is_seeded_valid_and_clear_at_the_start() {
        let t = compare_template();
        let q0 = prepare(&t).unwrap().q0;
        let mut seen: Vec<(SceneFamily, Vec<aiauv_sim::ObstacleSpec>)> = Vec::new();
        for f in SceneFamily::ALL {
            assert_eq!(f.name().parse::<SceneFamily>().unwrap(), f);
            for k in 0..SCENES {
                let a = family_scene(&t, f, 11, k).unwrap();
                assert_eq!(a, family_scene(&t, f, 11, k).unwrap(), "{f} scene {k}");
                prepare(&a).unwrap();
                let c = least_clearance(&a, &q0, 0.0).unwrap();
                assert!(c >= START_CLEARANCE, "{f} scene {k} starts {c} m clear");
                if f != SceneFamily::Default {
                    assert!(a.name.contains(f.name()), "{}", a.name);
                }
                assert!(
                    !seen.iter().any(|(g, o)| *g != f && *o == a.obstacles),
                    "{f} scene {k} is a scene of another family"
                );
                seen.push((f, a.obstacles));
            }
        }
        let e = "warm".parse::<SceneFamily>().unwrap_err();
        assert!(e.contains("warm") && e.contains("squeeze"), "{e}");
    }

    /// The default family is the generator of earlier versions: `random_scene` draws it.
    #[test]
    fn the_default_family_is_random_scene() {
        let t = compare_template();
        for k in 0..SCENES {
            assert_eq!(
                family_scene(&t, SceneFamily::Default, 2027, k).unwrap(),
                random_scene(&t, 2027, k).unwrap()
            );
        }
    }

    fn speed(m: &MotionSpec) -> f64 {
        match m {
            MotionSpec::ConstantVelocity { velocity: v } => {
                (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
            }
            _ => panic!("{m:?} is not a constant velocity"),
        }
    }

    fn centre(s: &ShapeSpec) -> [f64; 3] {
        match s {
            ShapeSpec::Sphere { centre, .. } => *centre,
            _ => panic!("{s:?} is not a ball"),
        }
    }

    /// Each family draws what its documentation says, measured on the scenes it returns.
    #[test]
    fn each_family_draws_its_distribution() {
        let t = compare_template();
        let p = prepare(&t).unwrap();
        let (q0, qd) = (p.q0.clone(), p.q_d0());
        for k in 0..SCENES {
            let fast = family_scene(&t, SceneFamily::Fast, 5, k).unwrap();
            assert_eq!(fast.obstacles.len(), 1);
            let v = speed(&fast.obstacles[0].motion);
            assert!((0.5..=2.0).contains(&v), "fast scene {k}: {v} m/s");

            // A close start: 0.03–0.05 m at t = 0 (bisected to well below a micrometre),
            // approaching: the clearance a moment later is smaller.
            let close = family_scene(&t, SceneFamily::Close, 5, k).unwrap();
            let c0 = least_clearance(&close, &q0, 0.0).unwrap();
            assert!(
                (START_CLEARANCE - 1e-9..=0.05 + 1e-9).contains(&c0),
                "close scene {k}: {c0} m"
            );
            let c1 = least_clearance(&close, &q0, 0.05).unwrap();
            assert!(c1 < c0, "close scene {k} does not approach: {c0} → {c1}");

            // Two jaws moving towards each other along one axis.
            let sq = family_scene(&t, SceneFamily::Squeeze, 5, k).unwrap();
            assert_eq!(sq.obstacles.len(), 2);
            let vel = |o: &aiauv_sim::ObstacleSpec| match o.motion {
                MotionSpec::ConstantVelocity { velocity } => velocity,
                _ => panic!(),
            };
            let (a, b) = (
                centre(&sq.obstacles[0].shape),
                centre(&sq.obstacles[1].shape),
            );
            let (va, vb) = (vel(&sq.obstacles[0]), vel(&sq.obstacles[1]));
            let dot = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
            let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            assert!(dot(va, ab) > 0.0 && dot(vb, ab) < 0.0, "squeeze scene {k}");
            let cos =
                dot(va, vb) / (speed(&sq.obstacles[0].motion) * speed(&sq.obstacles[1].motion));
            assert!((cos + 1.0).abs() < 1e-12, "squeeze scene {k}: cos {cos}");

            // The seabed within 0.05 m of the straight sweep (0.03 m or more at the start).
            let sb = family_scene(&t, SceneFamily::Seabed, 5, k).unwrap();
            let mut bed = sb.clone();
            bed.obstacles.retain(|o| o.name == "seabed");
            assert_eq!(bed.obstacles.len(), 1);
            let least = (0..=8)
                .map(|s| {
                    let l = f64::from(s) / 8.0;
                    let q: Vec<f64> = q0.iter().zip(&qd).map(|(a, b)| a + l * (b - a)).collect();
                    least_clearance(&bed, &q, 0.0).unwrap()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                (-1e-12..=0.05 + 1e-12).contains(&least),
                "seabed scene {k}: {least} m"
            );

            let acc = family_scene(&t, SceneFamily::Accelerating, 5, k).unwrap();
            assert!(matches!(
                acc.obstacles[0].motion,
                MotionSpec::Periodic { .. } | MotionSpec::Waypoints { .. }
            ));

            let clutter = family_scene(&t, SceneFamily::Clutter, 5, k).unwrap();
            assert!((5..=10).contains(&clutter.obstacles.len()));
            assert!(
                clutter
                    .obstacles
                    .iter()
                    .all(|o| o.motion == MotionSpec::Static)
            );
        }
    }
}

/// McNemar's exact p-value against the binomial sum in integers, and the paired counts of
/// constructed runs.
#[test]
fn paired_comparisons_count_discordant_scenes_and_test_them_exactly() {
    use aiauv_study::compare::{Paired, paired};
    let exact = |n: u64, k: u64| -> f64 {
        let c =
            |n: u64, i: u64| (0..i).fold(1u128, |a, j| a * u128::from(n - j) / u128::from(j + 1));
        let tail: u128 = (0..=k).map(|i| c(n, i)).sum();
        (2.0 * tail as f64 / 2f64.powi(n as i32)).min(1.0)
    };
    for n in 0..60u64 {
        for k in 0..=n {
            let p = Paired {
                a: AvoidMethod::Robust,
                b: AvoidMethod::Filter,
                scenes: n as usize,
                only_a: k as usize,
                only_b: (n - k) as usize,
                both: 0,
            };
            let want = if n == 0 { 1.0 } else { exact(n, k.min(n - k)) };
            assert!(
                (p.p_value() - want).abs() <= 1e-14 * want.max(1e-300),
                "n {n} k {k}: {} vs {want}",
                p.p_value()
            );
        }
    }
    // 1 of 10 discordant scenes one way: 2 (1 + 10) / 2¹⁰.
    let ten = Paired {
        a: AvoidMethod::Robust,
        b: AvoidMethod::Filter,
        scenes: 10,
        only_a: 9,
        only_b: 1,
        both: 0,
    };
    assert_eq!(ten.p_value(), 22.0 / 1024.0);
    // Runs of three scenes: safe with A only, with B only, with both; a fourth scene only A ran.
    let t = compare_template();
    let one = compare(&t, &FilterSpec::default(), 1, 4, 0).unwrap();
    let pick = |m: AvoidMethod| one.iter().find(|r| r.method == m).unwrap().clone();
    let mut runs = Vec::new();
    for (scene, (sa, sb)) in [(true, false), (false, true), (true, true)]
        .into_iter()
        .enumerate()
    {
        let (mut a, mut b) = (pick(AvoidMethod::Robust), pick(AvoidMethod::Filter));
        (a.scene, a.safe, b.scene, b.safe) = (scene as u64, sa, scene as u64, sb);
        runs.extend([a, b]);
    }
    let mut lone = pick(AvoidMethod::Robust);
    lone.scene = 3;
    runs.push(lone);
    let p = paired(&runs, AvoidMethod::Robust, AvoidMethod::Filter);
    assert_eq!((p.scenes, p.only_a, p.only_b, p.both), (3, 1, 1, 1));
}
