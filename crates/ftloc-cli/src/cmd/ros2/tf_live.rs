//! The sensor's pose from live `/tf` and `/tf_static`: the chain of
//! transforms from the world frame to the sensor frame, composed at each
//! wrench stamp as the bag reader does ([`ftloc_io::bag::tf`]), from the
//! transforms received so far.
//!
//! Each `TransformStamped` is `parent_from_child`. The chain goes up from
//! the sensor frame `S` and the world frame `W` to their nearest common
//! ancestor `C`: `world_from_sensor = C_from_W⁻¹ · C_from_S`. Static edges
//! hold for all time; each `/tf` edge is interpolated to the stamp on its
//! own ([`super::join::LiveTrack`]: linear position, slerp rotation, no
//! extrapolation), then the chain is composed, as tf2 does. While the
//! chain is not connected (the transforms have not all arrived) a stamp
//! waits, like a stamp ahead of a motion stream ([`super::join`]).

use std::collections::HashMap;

use ftloc_io::bag::tf_tree::{Tree, frame_name};
use nalgebra::Isometry3;

use super::join::{LiveTrack, Lookup};

/// The transforms received and the frames to join.
pub struct TfBuffer {
    world: String,
    /// The sensor frame (`None` until the first wrench names it).
    sensor: Option<String>,
    tree: Tree,
    dynamic: HashMap<String, LiveTrack<Isometry3<f64>>>,
    /// The chain's frames (from the sensor and from the world up to their
    /// common ancestor), found once the tree connects them and kept until a
    /// transform changes the tree.
    chain: Option<(Vec<String>, Vec<String>)>,
    /// Transforms received (`/tf` and `/tf_static`).
    pub received: u64,
    /// Transforms dropped: a frame given a second parent, or a `/tf`
    /// transform of a frame that `/tf_static` fixes.
    pub refused: u64,
}

impl TfBuffer {
    /// A buffer for the chain from `world` to `sensor` (`None`: the wrench
    /// messages' `frame_id`, set with [`Self::set_sensor_frame`]).
    pub fn new(world: &str, sensor: Option<&str>) -> Self {
        Self {
            world: frame_name(world).to_owned(),
            sensor: sensor.map(|s| frame_name(s).to_owned()),
            tree: Tree::default(),
            dynamic: HashMap::new(),
            chain: None,
            received: 0,
            refused: 0,
        }
    }

    /// Sets the sensor frame when none was given.
    pub fn set_sensor_frame(&mut self, sensor: &str) {
        if self.sensor.is_none() && !sensor.is_empty() {
            self.sensor = Some(frame_name(sensor).to_owned());
            self.chain = None;
        }
    }

    /// Adds a transform `parent_from_child` stamped `t_ns`; `fixed` for
    /// `/tf_static`.
    pub fn push(&mut self, parent: &str, child: &str, t_ns: i64, pose: Isometry3<f64>, fixed: bool) {
        self.received += 1;
        let (parent, child) = (frame_name(parent), frame_name(child));
        if self
            .tree
            .parents
            .get(child)
            .is_none_or(|p| p.as_deref() != Some(parent))
        {
            self.chain = None; // a new frame or edge: the chain may change
        }
        if (!fixed && self.tree.statics.contains_key(child)) || self.tree.edge(parent, child).is_err() {
            self.refused += 1;
            return;
        }
        if fixed {
            self.tree.statics.insert(child.to_owned(), (parent.to_owned(), pose));
            self.dynamic.remove(child);
        } else {
            self.dynamic.entry(child.to_owned()).or_default().push(t_ns, pose);
        }
    }

    /// `C_from_frame` along `up` (the frames from one end up to `C`).
    fn up_to_common(
        tree: &Tree,
        dynamic: &mut HashMap<String, LiveTrack<Isometry3<f64>>>,
        up: &[String],
        t_ns: i64,
    ) -> Lookup<Isometry3<f64>> {
        let mut acc = Isometry3::identity();
        let mut waiting = false;
        for edge in up.windows(2) {
            let child = &edge[0];
            let parent_from_child = match tree.statics.get(child) {
                Some((_, pose)) => *pose,
                None => match dynamic.get_mut(child).map(|track| track.at(t_ns)) {
                    Some(Lookup::Value(pose)) => pose,
                    Some(Lookup::Missing) => return Lookup::Missing,
                    Some(Lookup::Wait) | None => {
                        waiting = true;
                        continue;
                    }
                },
            };
            acc = parent_from_child * acc;
        }
        if waiting { Lookup::Wait } else { Lookup::Value(acc) }
    }

    /// `world_from_sensor` at `t_ns` (non-decreasing stamps).
    pub fn at(&mut self, t_ns: i64) -> Lookup<Isometry3<f64>> {
        if self.chain.is_none()
            && let Some(sensor) = &self.sensor
        {
            self.chain = self.tree.chain(&self.world, sensor);
        }
        let Some((up_sensor, up_world)) = &self.chain else {
            return Lookup::Wait;
        };
        let c_from_s = Self::up_to_common(&self.tree, &mut self.dynamic, up_sensor, t_ns);
        let c_from_w = Self::up_to_common(&self.tree, &mut self.dynamic, up_world, t_ns);
        match (c_from_s, c_from_w) {
            (Lookup::Value(c_from_s), Lookup::Value(c_from_w)) => Lookup::Value(c_from_w.inverse() * c_from_s),
            (Lookup::Missing, _) | (_, Lookup::Missing) => Lookup::Missing,
            _ => Lookup::Wait,
        }
    }

    /// Why there is no pose yet, for people: the chain's state and the frames seen.
    pub fn describe(&self) -> String {
        let sensor = self.sensor.as_deref().unwrap_or("(the wrench frame, not yet known)");
        match self.tree.chain(&self.world, sensor) {
            Some((up_sensor, up_world)) => {
                let mut frames = up_world;
                frames.extend(up_sensor.iter().rev().skip(1).cloned());
                format!("chain {}", frames.join(" → "))
            }
            None => format!(
                "no chain from {} to {sensor} yet; frames received: {}",
                self.world,
                self.tree.listing()
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};

    const MS: i64 = 1_000_000;

    fn pose(x: f64, yaw: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(x, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        )
    }

    #[test]
    fn the_chain_composes_static_and_interpolated_dynamic_edges() {
        let mut tf = TfBuffer::new("/world", None);
        tf.push("world", "base", 0, pose(1.0, 0.0), true);
        assert_eq!(tf.at(MS), Lookup::Wait, "no sensor frame yet");
        tf.set_sensor_frame("ft_sensor");
        assert_eq!(tf.at(MS), Lookup::Wait, "chain not connected");
        tf.push("tool0", "ft_sensor", 0, pose(0.0, 0.5), true);
        tf.push("base", "tool0", 0, pose(0.0, 0.0), false);
        tf.push("base", "tool0", 2 * MS, pose(0.2, 0.2), false);
        let Lookup::Value(w_from_s) = tf.at(MS) else {
            panic!("{}", tf.describe())
        };
        let expected = pose(1.0, 0.0) * pose(0.1, 0.1) * pose(0.0, 0.5);
        assert!((w_from_s.translation.vector - expected.translation.vector).norm() < 1e-12);
        assert!(w_from_s.rotation.angle_to(&expected.rotation) < 1e-12);
        assert!(
            tf.describe().contains("world → base → tool0 → ft_sensor"),
            "{}",
            tf.describe()
        );
        assert_eq!(tf.at(3 * MS), Lookup::Wait, "past the last /tf transform");
    }

    #[test]
    fn the_world_side_is_inverted_and_conflicting_transforms_are_refused() {
        let mut tf = TfBuffer::new("camera", Some("ft_sensor"));
        tf.push("base", "camera", 0, pose(0.0, 1.0), true);
        tf.push("base", "ft_sensor", 0, pose(2.0, 0.0), true);
        let Lookup::Value(c_from_s) = tf.at(5 * MS) else {
            panic!("{}", tf.describe())
        };
        let expected = pose(0.0, 1.0).inverse() * pose(2.0, 0.0);
        assert!((c_from_s.translation.vector - expected.translation.vector).norm() < 1e-12);
        tf.push("elsewhere", "ft_sensor", 0, pose(0.0, 0.0), true); // a second parent
        tf.push("base", "ft_sensor", 6 * MS, pose(0.0, 0.0), false); // static already
        assert_eq!((tf.received, tf.refused), (4, 2));
        assert!(matches!(tf.at(7 * MS), Lookup::Value(_)));
    }

    #[test]
    fn a_stamp_before_a_dynamic_edge_starts_has_no_pose() {
        let mut tf = TfBuffer::new("base", Some("tool0"));
        tf.push("base", "tool0", 10 * MS, pose(0.0, 0.0), false);
        assert_eq!(tf.at(5 * MS), Lookup::Missing);
    }
}
