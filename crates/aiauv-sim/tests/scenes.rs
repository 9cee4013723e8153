//! Random scenes and the comparison of methods: seeded, clear at start and goal, deterministic.

use aiauv_sim::compare::{AvoidMethod, CompareRun, aggregate, compare, compare_template};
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

fn without_times(mut r: Vec<CompareRun>) -> Vec<CompareRun> {
    r.iter_mut().for_each(|x| x.wall_time_s = 0.0);
    r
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
    assert_eq!(a.len(), 3 * 5);
    assert!(a.iter().all(|r| r.method != AvoidMethod::Predicted));
    let rows = aggregate(&a);
    assert_eq!(rows.len(), 5);
    for row in &rows {
        let mine: Vec<&CompareRun> = a.iter().filter(|r| r.method == row.method).collect();
        let free = mine.iter().filter(|r| r.collision_free).count();
        assert_eq!(row.collision_free, free as f64 / 3.0);
        let safe = mine.iter().filter(|r| r.safe).count();
        assert_eq!(row.safe, safe as f64 / 3.0);
        let worst = mine
            .iter()
            .map(|r| r.min_clearance)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(row.worst_clearance, worst);
    }
}
