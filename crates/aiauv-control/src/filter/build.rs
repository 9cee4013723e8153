//! Building a [`SafetyFilter`]: its rows in the program's order, their classes and α, and every
//! buffer of a call sized once.

use super::program::HARD;
use super::{CONTACT, FilterConfig, FilterReport, LIMIT, RowKind, SafetyFilter, TORQUE};
use crate::BarrierWeights;
use crate::margins::MarginLayout;
use crate::margins::{LinkRates, RowGeometry, Screen};

impl SafetyFilter {
    /// A filter for the weights' barriers (pairs, joints, obstacles) and, if limited, torques.
    pub fn new(cfg: FilterConfig, w: &BarrierWeights) -> Self {
        let n = w.q_d.len();
        let mt = cfg.thrusters.as_ref().map_or(0, |t| t.max_force.len());
        let kinds = row_kinds(&cfg, w, n, mt);
        let class = row_classes(&cfg, &kinds);
        let alpha1 = row_alphas(&cfg, &kinds);
        let (nin, m) = (n + mt, kinds.len());
        let mut h = vec![1.0; nin];
        if let Some(t) = &cfg.thrusters {
            h[n..].fill(t.weight);
        }
        Self {
            program: super::program::Program::new(nin, m),
            g: vec![0.0; m * nin],
            b: vec![0.0; m],
            f: vec![0.0; nin],
            jq: vec![0.0; n],
            geometry: vec![RowGeometry::default(); m],
            gains: vec![[0.0; 2]; m],
            braking: super::braking::Braking::new(n),
            no_capacity: 0,
            joints: vec![0.0; m * n],
            u: vec![0.0; n],
            thrust: vec![0.0; mt],
            report: FilterReport::default(),
            screening: true,
            screens: vec![Screen::default(); m],
            levers: vec![0.0; m * n],
            fixed: vec![(0.0, 0.0); m],
            rates: LinkRates::new(w.model.chain.links(), n),
            deferred: Vec::with_capacity(m),
            is_deferred: vec![false; m],
            live: Vec::with_capacity(m),
            place: vec![usize::MAX; m],
            g_live: vec![0.0; m * nin],
            b_live: vec![0.0; m],
            class_live: vec![0; m],
            guess: Vec::with_capacity(nin),
            lambda: vec![0.0; m],
            slack: vec![0.0; m],
            abar: vec![0.0; 6 + n],
            built: 0,
            solves: 0,
            observer: cfg
                .observer
                .map(|o| super::DisturbanceObserver::new(o, 6 + n)),
            obs_zeta: vec![0.0; 6 + n],
            obs_pred: vec![0.0; 6 + n],
            obs_bound: vec![0.0; 6 + n],
            obs_initial: vec![0.0; 6 + n],
            obs_base: false,
            u_prev: vec![0.0; n],
            thrust_prev: vec![0.0; mt],
            observed: 0,
            alpha1,
            started: false,
            desc: super::Description {
                n,
                m: mt,
                kinds,
                class,
                h,
                cfg,
            },
        }
    }
}

/// Every row of the filter for the weights `w` of `n` joints and `mt` thruster inputs, in the
/// program's order: a row for each side of each margin of the weights' layout
/// ([`MarginLayout`]: the pairs of (50), both limits of each joint (47), every (obstacle,
/// link)), then, with a torque limit, both torque bounds of each joint, and both force bounds of
/// each thruster input.
fn row_kinds(cfg: &FilterConfig, w: &BarrierWeights, n: usize, mt: usize) -> Vec<RowKind> {
    let mut kinds: Vec<RowKind> = MarginLayout::new(w, &[])
        .ids()
        .iter()
        .flat_map(|&id| {
            id.sides()
                .iter()
                .map(move |&upper| RowKind::Barrier { id, upper })
        })
        .collect();
    if cfg.torque_limit.is_some() {
        for joint in 0..n {
            for upper in [true, false] {
                kinds.push(RowKind::Torque { joint, upper });
            }
        }
    }
    for thruster in 0..mt {
        for upper in [true, false] {
            kinds.push(RowKind::Thrust { thruster, upper });
        }
    }
    kinds
}

/// The slack class of each row: limits, contacts, soft torque bounds, and hard rows.
fn row_classes(cfg: &FilterConfig, kinds: &[RowKind]) -> Vec<u8> {
    kinds
        .iter()
        .map(|k| match k {
            RowKind::Barrier { id, .. } if id.is_joint_limit() => LIMIT,
            RowKind::Barrier { .. } => CONTACT,
            RowKind::Torque { .. } if !cfg.hard_torque => TORQUE,
            _ => HARD,
        })
        .collect()
}

/// Each row's α₁ of (53): the joints' limit α, every other row the contact α.
fn row_alphas(cfg: &FilterConfig, kinds: &[RowKind]) -> Vec<f64> {
    kinds.iter().map(|k| k.alpha(cfg)[0]).collect()
}
