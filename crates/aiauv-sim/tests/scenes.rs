//! Random scenes and the comparison of methods: seeded, clear at start and goal, deterministic.

use aiauv_sim::compare::{
    AvoidMethod, CompareRun, MARGIN_TOLERANCE, aggregate, compare, compare_template, parse_runs,
    runs_csv,
};
use aiauv_sim::scenes::random_scene;
use aiauv_sim::{FilterSpec, ShapeSpec, prepare};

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
    assert_eq!(runs.len(), 7);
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
    assert_eq!(a.len(), 3 * 7);
    assert!(a.iter().all(|r| r.method != AvoidMethod::Predicted));
    let rows = aggregate(&a);
    assert_eq!(rows.len(), 7);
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
