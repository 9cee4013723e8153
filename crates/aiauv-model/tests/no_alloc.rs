//! One evaluation of every term of (37) and the forward dynamics allocate nothing.

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

#[test]
fn evaluate_and_forward_allocate_nothing() {
    let mut d = aiauv_model::Dynamics::new(aiauv_model::Vehicle::paper(-0.0425)).unwrap();
    let quat = [0.9, 0.1, -0.3, 0.2];
    let q = [0.3; 8];
    let zeta = [0.1; 14];
    let tau = [1.0; 14];
    let mut acc = [0.0; 14];
    let mut minv = [0.0; 64];
    let mut b = [0.0; 14 * 7];
    let mut c = [0.0; 14 * 14];
    d.evaluate(&quat, &q, &zeta);
    let n = test_support::count(|| {
        for _ in 0..50 {
            d.evaluate(&quat, &q, &zeta);
            d.forward(&tau, &mut acc).unwrap();
            d.minv_qq(&mut minv);
            d.joint_schur_complement(&mut minv).unwrap();
            d.joint_torques_for(&[0.1; 8], &mut [0.0; 8], &mut [0.0; 6])
                .unwrap();
            d.thruster_matrix(&mut b);
            d.mass_matrix(&q);
            d.coriolis_matrix(&q, &zeta, &mut c);
        }
    });
    assert_eq!(n, 0);
}

#[test]
fn evaluation_in_a_current_allocates_nothing() {
    use aiauv_model::current::{Current, GaussMarkov};
    use nalgebra::Vector3;
    let mut d = aiauv_model::Dynamics::new(aiauv_model::Vehicle::paper(-0.0425)).unwrap();
    let current = Current {
        gradient: [0.01, -0.02],
        gauss_markov: Some(GaussMarkov::generate([0.05, 0.05, 0.01], 60.0, 3.0, 100.0, 1).unwrap()),
        ..Current::constant(Vector3::new(0.2, -0.1, 0.0))
    };
    let (quat, q, zeta, tau) = ([0.9, 0.1, -0.3, 0.2], [0.3; 8], [0.1; 14], [1.0; 14]);
    let mut acc = [0.0; 14];
    let n = test_support::count(|| {
        for k in 0..50 {
            let at = current.at(0.7 * k as f64, -3.0, 0.1);
            d.evaluate_in_current(&quat, &q, &zeta, &at);
            d.forward(&tau, &mut acc).unwrap();
            d.joint_torques_for(&[0.1; 8], &mut [0.0; 8], &mut [0.0; 6])
                .unwrap();
        }
    });
    assert_eq!(n, 0);
}
