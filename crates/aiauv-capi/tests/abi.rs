//! The ABI from Rust: `update` through it is `Controller::update` (same numbers, bit for bit),
//! allocates nothing in its success and its error paths, and the handles are `Send`.

use aiauv_capi::*;
use aiauv_control::Measurement;
use std::ffi::CStr;
use std::ptr;

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

/// A controller of a built-in at `rate` Hz from ξ(0) = `xi0` (no search).
fn controller(name: &CStr, rate: f64, xi0: &[f64]) -> *mut AiauvController {
    let o = AiauvOptions {
        xi0: xi0.as_ptr(),
        xi0_len: xi0.len(),
        controller_rate: rate,
    };
    let mut h = ptr::null_mut();
    // SAFETY: valid string, options and output.
    let s = unsafe { aiauv_controller_from_builtin(name.as_ptr(), &o, &mut h) };
    assert_eq!(s, AiauvStatus::Ok, "{}", last());
    h
}

fn last() -> String {
    // SAFETY: a NUL-terminated string of this thread.
    unsafe { CStr::from_ptr(aiauv_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

fn message(h: *const AiauvController) -> String {
    // SAFETY: a live handle.
    unsafe { CStr::from_ptr(aiauv_controller_message(h)) }
        .to_string_lossy()
        .into_owned()
}

/// The prepared scenario, a ξ(0) and a measurement near the goal, where ξ̇ is not stiff (the
/// scenarios' own start has joints on their limits, where ξ(0) must be searched).
fn setting(name: &str, rate: f64) -> (aiauv_sim::Prepared, Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut s = aiauv_sim::Scenario::builtin(name).unwrap();
    s.simulation.controller_rate = Some(rate);
    let p = aiauv_sim::prepare(&s).unwrap();
    let qd = p.q_d0();
    let q: Vec<f64> = (0..p.n)
        .map(|i| qd[i] + 0.05 * (0.9 * i as f64).sin())
        .collect();
    let qdot: Vec<f64> = (0..p.n).map(|i| 0.02 * (1.3 * i as f64).cos()).collect();
    let mut xi: Vec<f64> = (0..p.n).map(|i| q[i] - qd[i] + 0.01).collect();
    xi.extend(qdot.iter().map(|v| v - 0.01));
    (p, xi, q, qdot)
}

fn c_measurement(q: &[f64], qdot: &[f64], obstacles: &[AiauvObstacleState]) -> AiauvMeasurement {
    AiauvMeasurement {
        q: q.as_ptr(),
        q_len: q.len(),
        qdot: qdot.as_ptr(),
        qdot_len: qdot.len(),
        base_position: [0.1, -0.2, 0.3],
        base_orientation: [0.99, 0.01, -0.02, 0.1],
        base_twist: [0.01, 0.0, -0.02, 0.001, 0.002, -0.003],
        obstacles: obstacles.as_ptr(),
        obstacles_len: obstacles.len(),
    }
}

/// `len` values at `p`.
fn read<'a>(p: *const f64, len: usize) -> &'a [f64] {
    if len == 0 {
        return &[];
    }
    // SAFETY: the library's view of `len` values, read before the next mutating call.
    unsafe { std::slice::from_raw_parts(p, len) }
}

#[test]
fn update_through_the_abi_is_the_controllers_own_bit_for_bit() {
    for name in ["paper-case2", "obstacle-pipe-filter"] {
        let (p, x0, q, qdot) = setting(name, 500.0);
        let mut rust = aiauv_sim::controller_for(&p, &x0).unwrap();
        let cname = std::ffi::CString::new(name).unwrap();
        let h = controller(&cname, 500.0, &x0);
        let mut world = p.world.state_buffer();
        for k in 0..50 {
            let t = k as f64 * 2e-3;
            p.world.states(t, &mut world);
            let c_obs: Vec<AiauvObstacleState> = world
                .iter()
                .map(|o| {
                    let a = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
                    match o.shape {
                        aiauv_model::geometry::Shape::Sphere { centre, radius } => {
                            AiauvObstacleState {
                                kind: AIAUV_SHAPE_SPHERE,
                                a: a(&centre),
                                radius,
                                velocity: a(&o.velocity),
                                ..Default::default()
                            }
                        }
                        aiauv_model::geometry::Shape::Capsule { a: e, b, radius } => {
                            AiauvObstacleState {
                                kind: AIAUV_SHAPE_CAPSULE,
                                a: a(&e),
                                b: a(&b),
                                radius,
                                velocity: a(&o.velocity),
                            }
                        }
                        aiauv_model::geometry::Shape::HalfSpace { point, normal } => {
                            AiauvObstacleState {
                                kind: AIAUV_SHAPE_HALF_SPACE,
                                a: a(&point),
                                b: a(&normal),
                                radius: 0.0,
                                velocity: a(&o.velocity),
                            }
                        }
                    }
                })
                .collect();
            let cm = c_measurement(&q, &qdot, &c_obs);
            let m = Measurement {
                base_position: cm.base_position,
                base_orientation: cm.base_orientation,
                base_twist: cm.base_twist,
                obstacles: &world,
                ..Measurement::joints(&q, &qdot)
            };
            let tau = rust.update(t, &m).unwrap().to_vec();
            // SAFETY: a live handle and a valid measurement.
            let s = unsafe { aiauv_controller_update(h, t, &cm) };
            assert_eq!(s, AiauvStatus::Ok, "{name} at t = {t}: {}", message(h));
            let mut len = 0;
            // SAFETY: live handle, writable length.
            let (c, u, f, xi) = unsafe {
                let c = read(aiauv_controller_command(h, &mut len), len);
                let u = read(aiauv_controller_u_applied(h, &mut len), len);
                let f = read(aiauv_controller_thrust(h, &mut len), len);
                let xi = read(aiauv_controller_xi(h, &mut len), len);
                (c.to_vec(), u.to_vec(), f.to_vec(), xi.to_vec())
            };
            assert_eq!(c, tau, "{name}: torques at t = {t}");
            assert_eq!(u, rust.u_applied(), "{name}: u_applied at t = {t}");
            assert_eq!(f, rust.thrust(), "{name}: thrust at t = {t}");
            assert_eq!(xi, rust.xi(), "{name}: ξ at t = {t}");
            let mut cert = AiauvCertificate::default();
            // SAFETY: as above.
            let s = unsafe { aiauv_controller_certificate(h, &mut cert) };
            assert_eq!(s, AiauvStatus::Ok);
            assert_eq!(cert, AiauvCertificate::from(rust.certificate().unwrap()));
            let mut r = AiauvFilterReport::default();
            // SAFETY: as above.
            let s = unsafe { aiauv_controller_filter_report(h, &mut r) };
            assert_eq!(s, AiauvStatus::Ok);
            match rust.filter() {
                Some(fl) => assert_eq!(r, AiauvFilterReport::from(fl.report())),
                None => assert_eq!(r, AiauvFilterReport::default()),
            }
        }
        // SAFETY: created above, freed once.
        unsafe { aiauv_controller_free(h) };
    }
}

#[test]
fn update_allocates_nothing_when_it_succeeds_or_refuses() {
    // The counter sees an allocation when there is one.
    assert_eq!(
        test_support::count(|| drop(std::hint::black_box(vec![1u8]))),
        1
    );
    for name in [c"paper-case2", c"obstacle-pipe-filter"] {
        let (p, x0, q, qdot) = setting(name.to_str().unwrap(), 500.0);
        let h = controller(name, 500.0, &x0);
        let mut world = p.world.state_buffer();
        p.world.states(0.0, &mut world);
        let obs = vec![
            AiauvObstacleState {
                kind: AIAUV_SHAPE_SPHERE,
                a: [3.0, 3.0, 3.0],
                radius: 0.1,
                ..Default::default()
            };
            world.len()
        ];
        let good = c_measurement(&q, &qdot, &obs);
        let mut bad_q = q.clone();
        bad_q[2] = f64::NAN;
        let nan = c_measurement(&bad_q, &qdot, &obs);
        let short = c_measurement(&q[..5], &qdot, &obs);
        // SAFETY: live handle, valid measurements.
        unsafe {
            assert_eq!(aiauv_controller_update(h, 0.0, &good), AiauvStatus::Ok);
        }
        let (mut cert, mut margins, mut report) = (
            AiauvCertificate::default(),
            std::mem::MaybeUninit::<AiauvMargins>::uninit(),
            AiauvFilterReport::default(),
        );
        let mut statuses = Vec::with_capacity(6 * 200);
        let n = test_support::count(|| {
            for k in 1..200 {
                let t = k as f64 * 2e-3;
                // SAFETY: as above.
                unsafe {
                    statuses.push(aiauv_controller_update(h, t, &good));
                    statuses.push(aiauv_controller_certificate(h, &mut cert));
                    statuses.push(aiauv_controller_margins(h, margins.as_mut_ptr()));
                    statuses.push(aiauv_controller_filter_report(h, &mut report));
                    statuses.push(aiauv_controller_update(h, t, &nan));
                    statuses.push(aiauv_controller_update(h, t, &short));
                }
            }
        });
        assert_eq!(n, 0, "{name:?}: the calls allocated");
        for c in statuses.chunks(6) {
            assert_eq!(c[..4], [AiauvStatus::Ok; 4], "{name:?}");
            assert_eq!(c[4..], [AiauvStatus::NonFinite, AiauvStatus::WrongLength]);
        }
        assert_eq!(message(h), "q has 5 entries where 8 are needed");
        // SAFETY: created above.
        unsafe { aiauv_controller_free(h) };
    }
}

#[test]
fn handles_are_send_and_independent_across_threads() {
    fn send<T: Send>() {}
    send::<Box<AiauvController>>();
    send::<Box<AiauvSim>>();
    let (_, x0, q, qdot) = setting("paper-case2", 500.0);
    let run = |x0: Vec<f64>, q: Vec<f64>, qdot: Vec<f64>| {
        let h = controller(c"paper-case2", 500.0, &x0);
        let m = c_measurement(&q, &qdot, &[]);
        for k in 0..20 {
            // SAFETY: this thread's handle.
            let s = unsafe { aiauv_controller_update(h, k as f64 * 2e-3, &m) };
            assert_eq!(s, AiauvStatus::Ok);
        }
        let mut len = 0;
        // SAFETY: as above.
        let c = unsafe { read(aiauv_controller_command(h, &mut len), len).to_vec() };
        // SAFETY: as above.
        unsafe { aiauv_controller_free(h) };
        c
    };
    let threads: Vec<_> = (0..2)
        .map(|_| {
            let (x0, q, qdot) = (x0.clone(), q.clone(), qdot.clone());
            std::thread::spawn(move || run(x0, q, qdot))
        })
        .collect();
    let out: Vec<Vec<f64>> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    assert_eq!(out[0], out[1]);
    assert_eq!(out[0], run(x0, q, qdot));
}

#[test]
fn null_arguments_are_refused_with_their_status() {
    let mut h = ptr::null_mut();
    // SAFETY: NULL strings are what is tested.
    unsafe {
        assert_eq!(
            aiauv_controller_from_builtin(ptr::null(), ptr::null(), &mut h),
            AiauvStatus::NullArgument
        );
        assert!(h.is_null());
        assert_eq!(last(), "name is NULL; a valid pointer is needed");
        assert_eq!(
            aiauv_controller_from_builtin(c"paper-case2".as_ptr(), ptr::null(), ptr::null_mut()),
            AiauvStatus::NullArgument
        );
        assert_eq!(
            aiauv_controller_update(ptr::null_mut(), 0.0, ptr::null()),
            AiauvStatus::NullArgument
        );
        let mut len = 7;
        assert!(aiauv_controller_command(ptr::null(), &mut len).is_null());
        assert_eq!(len, 0);
        assert_eq!(
            CStr::from_ptr(aiauv_controller_message(ptr::null())).to_bytes(),
            b""
        );
        aiauv_controller_free(ptr::null_mut());
        assert_eq!(
            CStr::from_ptr(aiauv_status_name(3)).to_str().unwrap(),
            "non_finite"
        );
        assert_eq!(
            CStr::from_ptr(aiauv_status_name(99)).to_str().unwrap(),
            "unknown"
        );
    }
}

#[test]
fn a_clone_is_independent_and_continues_identically() {
    let (_, x0, q, qdot) = setting("paper-case2", 500.0);
    let a = controller(c"paper-case2", 500.0, &x0);
    let m = c_measurement(&q, &qdot, &[]);
    let mut b = ptr::null_mut();
    // SAFETY: live handles, valid measurement and outputs throughout.
    unsafe {
        assert_eq!(aiauv_controller_update(a, 0.0, &m), AiauvStatus::Ok);
        assert_eq!(aiauv_controller_clone(a, &mut b), AiauvStatus::Ok);
        let mut len = 0;
        let xi_b = read(aiauv_controller_xi(b, &mut len), len).to_vec();
        // Advancing the original leaves the copy where it was.
        assert_eq!(aiauv_controller_update(a, 2e-3, &m), AiauvStatus::Ok);
        assert_eq!(read(aiauv_controller_xi(b, &mut len), len), &xi_b[..]);
        assert_ne!(read(aiauv_controller_xi(a, &mut len), len), &xi_b[..]);
        // The copy's next call is the original's.
        assert_eq!(aiauv_controller_update(b, 2e-3, &m), AiauvStatus::Ok);
        let ca = read(aiauv_controller_command(a, &mut len), len).to_vec();
        assert_eq!(read(aiauv_controller_command(b, &mut len), len), &ca[..]);
        aiauv_controller_free(b);
        assert_eq!(
            aiauv_controller_clone(ptr::null(), &mut b),
            AiauvStatus::NullArgument
        );
        aiauv_controller_free(a);
    }
}
