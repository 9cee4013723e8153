//! The obstacle tracker against independent truths: statistical consistency over seeded Monte
//! Carlo runs of a target driven by continuous white acceleration (simulated finely, not with the
//! filter's own Q), convergence on a noiseless constant-velocity target, a symmetric positive
//! definite covariance, late detections, refusals, and no allocation on the hot path.

use aiauv_control::ControlError;
use aiauv_control::tracker::{Estimate, TrackRefusal, Tracker, TrackerConfig, UpdateOutcome};
use nalgebra::{Matrix3, Matrix6, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

fn unit<R: Rng>(r: &mut R) -> f64 {
    (r.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Box–Muller.
fn normal<R: Rng>(r: &mut R) -> f64 {
    let u1 = 1.0 - unit(r);
    let u2 = unit(r);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The `p` quantile of χ² with `k` degrees of freedom by the Wilson–Hilferty approximation,
/// `k (1 − 2/(9k) + z_p √(2/(9k)))³` (`z_p` the standard normal quantile).
fn chi2_quantile(k: f64, z_p: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z_p * a.sqrt()).powi(3)
}

const Z975: f64 = 1.959_963_984_540_054;

#[test]
fn wilson_hilferty_matches_the_chi2_table() {
    // Abramowitz & Stegun, table 26.8: χ²₁₀₀ at 0.025 and 0.975 = 74.2219, 129.561.
    assert!((chi2_quantile(100.0, -Z975) - 74.2219).abs() < 0.01);
    assert!((chi2_quantile(100.0, Z975) - 129.561).abs() < 0.01);
}

fn cfg(capacity: usize, sigma: f64, q: f64, sv0: f64) -> TrackerConfig {
    TrackerConfig {
        capacity,
        sigma,
        q,
        initial_speed_sigma: sv0,
    }
}

fn nees(e: &Estimate, p: &[f64; 3], v: &[f64; 3]) -> f64 {
    let mut err = nalgebra::Vector6::zeros();
    for i in 0..3 {
        err[i] = p[i] - e.position[i];
        err[i + 3] = v[i] - e.velocity[i];
    }
    let c = e.covariance.cholesky().expect("P positive definite");
    err.dot(&c.solve(&err))
}

/// (a) Over 10 000 seeded runs of a target moving under continuous white acceleration of density q
/// (integrated with 20 piecewise-constant substeps per detection period, so the truth does not
/// use the filter's Q), detections with noise σ, and a start velocity drawn from the filter's own
/// prior, the average NEES (6 dof) and NIS (3 dof) at several times lie within their two-sided
/// 95 % bounds, `χ²_{Nn}(0.025)/N` and `χ²_{Nn}(0.975)/N` (Bar-Shalom et al. 2001, §5.4.2).
#[test]
fn nees_and_nis_are_chi2_consistent_over_monte_carlo_runs() {
    let (sigma, q, sv0, dt, steps, sub) = (0.01, 0.1, 0.5, 0.1, 50usize, 20usize);
    let runs = 10_000usize;
    let checks = [1usize, 2, 5, 10, 20, 35, 50];
    let mut nees_sum = vec![0.0; checks.len()];
    let mut nis_sum = vec![0.0; checks.len()];
    for run in 0..runs {
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        rng.set_stream(run as u64);
        let mut p = [1.0, -2.0, 0.5];
        let mut v = [0.0; 3];
        for vi in &mut v {
            *vi = sv0 * normal(&mut rng);
        }
        let mut tr = Tracker::new(cfg(1, sigma, q, sv0)).unwrap();
        for k in 0..=steps {
            if k > 0 {
                let h = dt / sub as f64;
                for _ in 0..sub {
                    for i in 0..3 {
                        let a = (q / h).sqrt() * normal(&mut rng);
                        p[i] += v[i] * h + 0.5 * a * h * h;
                        v[i] += a * h;
                    }
                }
            }
            let t = k as f64 * dt;
            let z = [
                p[0] + sigma * normal(&mut rng),
                p[1] + sigma * normal(&mut rng),
                p[2] + sigma * normal(&mut rng),
            ];
            let out = tr.update(0, t, z).unwrap();
            if let Some(c) = checks.iter().position(|&c| c == k) {
                let UpdateOutcome::Corrected { nis } = out else {
                    panic!("step {k}: {out:?}")
                };
                nis_sum[c] += nis;
                nees_sum[c] += nees(&tr.posterior(0).unwrap(), &p, &v);
            }
        }
    }
    let n = runs as f64;
    for (dof, sums, what) in [(6.0, &nees_sum, "NEES"), (3.0, &nis_sum, "NIS")] {
        let lo = chi2_quantile(n * dof, -Z975) / n;
        let hi = chi2_quantile(n * dof, Z975) / n;
        for (c, s) in checks.iter().zip(sums.iter()) {
            let avg = s / n;
            eprintln!("{what} at step {c}: {avg:.3} in [{lo:.3}, {hi:.3}]");
            assert!(
                (lo..=hi).contains(&avg),
                "{what} at step {c}: {avg} outside [{lo}, {hi}]"
            );
        }
    }
}

/// (b) A noiseless constant-velocity target: the estimate converges to the truth, position and
/// velocity, while the covariance shrinks to its steady state.
#[test]
fn a_noiseless_constant_velocity_target_is_tracked_to_the_truth() {
    let (sigma, q, dt) = (0.01, 1e-6, 0.1);
    let (p0, v) = ([2.0, -1.0, 0.5], [0.1, -0.05, 0.02]);
    let mut tr = Tracker::new(cfg(1, sigma, q, 1.0)).unwrap();
    let mut rows = Vec::new();
    for k in 0..=600 {
        let t = k as f64 * dt;
        let z = [p0[0] + v[0] * t, p0[1] + v[1] * t, p0[2] + v[2] * t];
        tr.update(0, t, z).unwrap();
        if [10, 100, 300, 600].contains(&k) {
            let e = tr.posterior(0).unwrap();
            let ep = (Vector3::from(e.position) - Vector3::from(z)).norm();
            let ev = (Vector3::from(e.velocity) - Vector3::from(v)).norm();
            let sd = (e.position_bound(1.0), e.velocity_bound(1.0));
            eprintln!(
                "t = {t:5.1} s: |e_p| = {ep:.3e} m, |e_v| = {ev:.3e} m/s, σ_p = {:.3e}, σ_v = {:.3e}",
                sd.0, sd.1
            );
            rows.push((ep, ev, sd.0, sd.1));
        }
    }
    for w in rows.windows(2) {
        assert!(w[1].0 < w[0].0 && w[1].1 < w[0].1, "{rows:?}");
        assert!(w[1].2 <= w[0].2 && w[1].3 <= w[0].3, "{rows:?}");
    }
    let last = rows.last().unwrap();
    assert!(last.0 < 1e-13 && last.1 < 1e-13, "{last:?}");
}

fn assert_spd(p: &Matrix6<f64>, what: &str) {
    for i in 0..6 {
        for j in 0..6 {
            assert_eq!(p[(i, j)], p[(j, i)], "{what}: asymmetric at ({i}, {j})");
        }
    }
    let ev = p.symmetric_eigenvalues();
    assert!(ev.min() > 0.0, "{what}: eigenvalues {ev:?}");
    assert!(p.cholesky().is_some(), "{what}");
}

/// (c) The covariance stays symmetric positive definite, posterior and predicted, also with a
/// detection far more precise than the prior (σ = 1 µm against σ_v0 = 10 m/s) and long gaps.
#[test]
fn the_covariance_stays_symmetric_positive_definite() {
    for (sigma, q, sv0) in [(0.01, 1e-3, 0.5), (1e-6, 1e-8, 10.0), (1.0, 10.0, 1e-3)] {
        let mut tr = Tracker::new(cfg(1, sigma, q, sv0)).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut t = 0.0;
        for k in 0..400 {
            t += if k % 50 == 49 {
                100.0
            } else {
                0.01 + 0.2 * unit(&mut rng)
            };
            let z = [normal(&mut rng), normal(&mut rng), normal(&mut rng)];
            tr.update(0, t, z).unwrap();
            let what = format!("σ = {sigma}, q = {q}, step {k}");
            assert_spd(&tr.posterior(0).unwrap().covariance, &what);
            assert_spd(&tr.predict(0, t + 3.0).unwrap().covariance, &what);
        }
    }
}

/// (d) A detection delivered late (after read-outs at later times) gives the same estimate as the
/// same detection delivered at its stamp; a detection older than the posterior is refused and
/// changes nothing.
#[test]
fn a_late_detection_equals_the_on_time_one() {
    let c = cfg(2, 0.02, 1e-3, 1.0);
    let mut on_time = Tracker::new(c).unwrap();
    let mut late = Tracker::new(c).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let det = |k: usize, rng: &mut ChaCha8Rng| {
        let t = 0.1 * k as f64;
        [
            0.3 * t + 0.02 * normal(rng),
            1.0 - 0.1 * t,
            0.05 * normal(rng),
        ]
    };
    for k in 0..10 {
        let z = det(k, &mut rng);
        on_time.update(1, 0.1 * k as f64, z).unwrap();
        late.update(1, 0.1 * k as f64, z).unwrap();
    }
    let z = det(10, &mut rng);
    on_time.update(1, 1.0, z).unwrap();
    // The late bank is read by the controller at 200 Hz until the detection arrives at 1.08 s.
    for i in 0..17 {
        let t = 0.9 + 0.005 * i as f64;
        let _ = late.predict(1, t).unwrap();
    }
    late.update(1, 1.0, z).unwrap();
    for t in [1.0, 1.08, 1.5] {
        assert_eq!(on_time.predict(1, t), late.predict(1, t));
    }
    // Out of order: refused, typed, nothing changed.
    let before = late.posterior(1).unwrap();
    assert_eq!(
        late.update(1, 0.95, [0.0; 3]),
        Err(TrackRefusal::OutOfOrder {
            id: 1,
            stamp: 0.95,
            estimate_time: 1.0
        })
    );
    assert_eq!(late.posterior(1).unwrap(), before);
    assert!(matches!(
        late.predict(1, 0.99),
        Err(TrackRefusal::OutOfOrder { .. })
    ));
    // Wrong slot, empty slot, non-finite detection.
    assert_eq!(
        late.update(2, 1.1, [0.0; 3]),
        Err(TrackRefusal::NoSlot { id: 2, capacity: 2 })
    );
    assert_eq!(late.predict(0, 1.1), Err(TrackRefusal::Empty { id: 0 }));
    assert!(matches!(
        late.update(1, 1.1, [f64::NAN, 0.0, 0.0]),
        Err(TrackRefusal::NonFinite { id: 1, .. })
    ));
    assert_eq!(late.posterior(1).unwrap(), before);
}

/// A track starts at its first detection: position from it, velocity 0, the documented prior.
#[test]
fn a_track_starts_at_its_first_detection() {
    let mut tr = Tracker::new(cfg(3, 0.05, 1e-3, 2.0)).unwrap();
    assert!(!tr.is_tracked(2));
    assert_eq!(
        tr.update(2, 4.0, [1.0, 2.0, 3.0]),
        Ok(UpdateOutcome::Started)
    );
    let e = tr.posterior(2).unwrap();
    assert_eq!(
        (e.time, e.position, e.velocity),
        (4.0, [1.0, 2.0, 3.0], [0.0; 3])
    );
    let mut p = Matrix6::zeros();
    for i in 0..3 {
        p[(i, i)] = 0.05 * 0.05;
        p[(i + 3, i + 3)] = 4.0;
    }
    assert_eq!(e.covariance, p);
    assert!(matches!(
        tr.update(2, 4.1, [1.0, 2.0, 3.0]),
        Ok(UpdateOutcome::Corrected { .. })
    ));
    tr.drop_track(2);
    assert!(!tr.is_tracked(2));
}

/// The bounds are `k √λ_max` of the position and velocity blocks, checked against power
/// iteration on a full (non-isotropic) covariance.
#[test]
fn the_bounds_are_k_sigma_of_the_largest_eigenvalue() {
    let l = Matrix6::from_fn(|i, j| {
        if j <= i {
            0.1 * (1.0 + i as f64) + 0.03 * j as f64
        } else {
            0.0
        }
    });
    let cov = l * l.transpose();
    let e = Estimate {
        time: 0.0,
        position: [0.0; 3],
        velocity: [0.0; 3],
        covariance: cov,
    };
    let power = |m: Matrix3<f64>| {
        let mut u = Vector3::new(1.0, 0.7, 0.3);
        for _ in 0..500 {
            u = (m * u).normalize();
        }
        u.dot(&(m * u))
    };
    let lp = power(cov.fixed_view::<3, 3>(0, 0).into_owned());
    let lv = power(cov.fixed_view::<3, 3>(3, 3).into_owned());
    assert!((e.position_bound(3.0) - 3.0 * lp.sqrt()).abs() < 1e-12 * lp.sqrt());
    assert!((e.velocity_bound(2.0) - 2.0 * lv.sqrt()).abs() < 1e-12 * lv.sqrt());
}

#[test]
fn bad_settings_are_typed_errors_naming_the_field() {
    let ok = TrackerConfig::default();
    for (c, field, value) in [
        (TrackerConfig { capacity: 0, ..ok }, "tracker.capacity", 0.0),
        (TrackerConfig { sigma: -0.1, ..ok }, "tracker.sigma", -0.1),
        (TrackerConfig { sigma: 0.0, ..ok }, "tracker.sigma", 0.0),
        (TrackerConfig { q: 0.0, ..ok }, "tracker.q", 0.0),
        (
            TrackerConfig {
                initial_speed_sigma: -1.0,
                ..ok
            },
            "tracker.initial_speed_sigma",
            -1.0,
        ),
    ] {
        match Tracker::new(c) {
            Err(ControlError::BadSetting {
                field: f, value: v, ..
            }) => {
                assert_eq!((f, v), (field, value));
            }
            other => panic!("{c:?}: {other:?}"),
        }
    }
    match Tracker::new(TrackerConfig { q: f64::NAN, ..ok }) {
        Err(ControlError::BadSetting { field, value, .. }) => {
            assert_eq!(field, "tracker.q");
            assert!(value.is_nan());
        }
        other => panic!("{other:?}"),
    }
    let msg = Tracker::new(TrackerConfig { sigma: -0.1, ..ok })
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("tracker.sigma") && msg.contains("-0.1"),
        "{msg}"
    );
}

/// `update`, `predict` and the bounds allocate nothing (the counter does see an allocation).
#[test]
fn update_and_predict_allocate_nothing() {
    assert_eq!(
        test_support::count(|| drop(std::hint::black_box(vec![1u8]))),
        1
    );
    let mut tr = Tracker::new(cfg(4, 0.01, 1e-3, 1.0)).unwrap();
    let mut acc = 0.0;
    let n = test_support::count(|| {
        for k in 0..200 {
            let t = 0.1 * k as f64;
            for id in 0..4 {
                let z = [t * id as f64, 1.0, -t];
                let _ = std::hint::black_box(tr.update(id, t, z));
                let e = tr.predict(id, t + 0.05).unwrap();
                acc += e.position_bound(3.0) + e.velocity_bound(3.0);
            }
            let _ = std::hint::black_box(tr.update(0, t - 1.0, [0.0; 3]));
        }
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0);
}
