//! What every reader of the margins shares, whatever their kind: the events a margin is spoken
//! of at ([`MarginEvent`]), where it is crossed ([`Located`]), its readable name
//! ([`MarginName`]), and the layout's questions that are not a kind's ([`MarginLayout::ids`],
//! [`MarginLayout::describe`]). The kinds' own questions are in their files, sent there by the
//! registry (`mod.rs`).

use super::{MarginId, MarginLayout};
use nalgebra::Vector3;
use std::fmt;

/// Where a margin is spoken of, which decides how [`MarginLayout::say`] words it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum MarginEvent {
    /// The robot's configuration crossed it (located between two integration steps).
    Crossed,
    /// The ξ configuration crossed it: the controller's weights pass a pole.
    XiCrossed,
    /// The ξ configuration is next to it: why a step size collapses.
    XiNear,
    /// A predicted run tracks it: the name of its predicted physical margin.
    Predicted,
    /// A recorded sample is past it (the clearance columns negative).
    Sampled,
}

/// Where on the robot a margin is crossed ([`MarginLayout::locate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    /// The point in the world: between the closest points of a pair, on the link's surface
    /// facing the obstacle, at the joint's origin.
    pub point: Vector3<f64>,
    /// The links (0-based) involved: both of a pair, the obstacle's link, the two a joint joins.
    pub links: Vec<usize>,
}

impl MarginLayout {
    /// Every margin, in order.
    pub fn ids(&self) -> &[MarginId] {
        &self.ids
    }

    /// Number of margins.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// What `id` is, for messages: `links 3 and 7`, `joint 2`, `link 7 and obstacle "pipe"`.
    pub fn describe(&self, id: MarginId) -> MarginName<'_> {
        MarginName { layout: self, id }
    }
}

/// The readable name of one margin ([`MarginLayout::describe`]).
#[derive(Debug, Clone, Copy)]
pub struct MarginName<'a> {
    layout: &'a MarginLayout,
    id: MarginId,
}

impl fmt::Display for MarginName<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.layout.name(self.id))
    }
}

/// The verb of a ξ configuration's message: `crossed the` or `is next to the`.
pub(super) fn xi_verb(event: MarginEvent) -> &'static str {
    if event == MarginEvent::XiNear {
        "is next to"
    } else {
        "crossed"
    }
}
