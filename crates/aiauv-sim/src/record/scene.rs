//! The scene columns of a trajectory: where every link frame and obstacle is in the world.

use super::Trajectory;
use aiauv_model::Chain;
use nalgebra::{Matrix3, Vector3};

impl Trajectory {
    /// This trajectory with the scene columns ([`crate::Columns::scene`]) appended: where every link
    /// frame and obstacle is in the world at each sample, for tools that draw the scene. The base
    /// pose is that of the run (`base_*` columns) or, on the double integrator, the origin (as the
    /// obstacle clearances assume). Already present: returned unchanged.
    pub fn with_scene(&self, chain: &Chain, world: &crate::World) -> Trajectory {
        if self.layout.scene.is_some() {
            return self.clone();
        }
        let mut layout = self.layout.clone();
        let at = layout.names.len();
        let axes = ["x", "y", "z"];
        for i in 1..=chain.links() {
            layout
                .names
                .extend(axes.iter().map(|a| format!("frame{i}_{a}")));
        }
        layout.names.extend(axes.iter().map(|a| format!("tip_{a}")));
        for o in world.obstacles() {
            layout
                .names
                .extend(axes.iter().map(|a| format!("pos_obstacle_{}_{a}", o.name)));
        }
        layout.scene = Some(at);
        let (old, new) = (self.layout.len(), layout.len());
        let mut values = Vec::with_capacity(self.len() * new);
        let mut pose = chain.new_pose();
        for k in 0..self.len() {
            let row = self.row(k);
            values.extend_from_slice(row);
            chain.pose_into(self.layout.q.of(row), &mut pose);
            let (p, r) = match self.layout.base {
                Some(b) => b.pose_in(row),
                None => (Vector3::zeros(), Matrix3::identity()),
            };
            let w = |v: Vector3<f64>| p + r * v;
            for o in &pose.origins {
                values.extend_from_slice(w(*o).as_slice());
            }
            let last = chain.links() - 1;
            let tip = pose.origins[last] + pose.rotations[last].column(0) * chain.lengths()[last];
            values.extend_from_slice(w(tip).as_slice());
            for o in world.obstacles() {
                let v = o.at(row[0]).reference_point();
                values.extend_from_slice(v.as_slice());
            }
            debug_assert_eq!(values.len(), (k + 1) * new);
        }
        debug_assert!(new >= old);
        Trajectory { layout, values }
    }
}
