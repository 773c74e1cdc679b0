//! The tree of tf frames: each frame's parent, the static edges, and the
//! chain between two frames. Shared by the bag reader ([`super::tf`]) and
//! the live node (`ftloc ros2`), which feed it transform by transform.
//!
//! Frame names are compared without a leading `/` (ROS 1 style names
//! match ROS 2 ones): [`frame_name`].

use std::collections::BTreeMap;

use nalgebra::Isometry3;

/// Frames listed at most by [`Tree::listing`].
const MAX_FRAMES_LISTED: usize = 40;

/// A frame name as compared: without a leading `/`.
pub fn frame_name(name: &str) -> &str {
    name.trim_start_matches('/')
}

/// The frames seen and their parents (`None`: a root so far).
#[derive(Debug, Clone, Default)]
pub struct Tree {
    /// Each frame's parent (`None`: a root so far).
    pub parents: BTreeMap<String, Option<String>>,
    /// Static edges: child → (parent, `parent_from_child`).
    pub statics: BTreeMap<String, (String, Isometry3<f64>)>,
}

impl Tree {
    fn frame(&mut self, name: &str) {
        if !self.parents.contains_key(name) {
            self.parents.insert(name.to_owned(), None);
        }
    }

    /// Records `parent → child`.
    ///
    /// # Errors
    /// `child` already has another parent: that parent's name.
    pub fn edge(&mut self, parent: &str, child: &str) -> Result<(), String> {
        self.frame(parent);
        match self.parents.get(child).cloned().flatten() {
            Some(p) if p != parent => Err(p),
            _ => {
                self.parents.insert(child.to_owned(), Some(parent.to_owned()));
                Ok(())
            }
        }
    }

    /// `frame`, its parent, its grandparent, ... up to a root.
    pub fn ancestors(&self, frame: &str) -> Vec<String> {
        let mut out = vec![frame.to_owned()];
        while let Some(Some(parent)) = self.parents.get(out.last().map_or("", String::as_str)) {
            if out.contains(parent) {
                break; // a cycle: not a tree
            }
            out.push(parent.clone());
        }
        out
    }

    /// The chain from `world` to `sensor`: the frames from the sensor up to
    /// the common ancestor, and from the world up to it (both ending there).
    pub fn chain(&self, world: &str, sensor: &str) -> Option<(Vec<String>, Vec<String>)> {
        let up_sensor = self.ancestors(sensor);
        let up_world = self.ancestors(world);
        let (i, j) = up_sensor
            .iter()
            .enumerate()
            .find_map(|(i, f)| up_world.iter().position(|g| g == f).map(|j| (i, j)))?;
        Some((up_sensor[..=i].to_vec(), up_world[..=j].to_vec()))
    }

    /// The frames for an error: `name (child of P)` or `name (root)`.
    pub fn listing(&self) -> String {
        if self.parents.is_empty() {
            return "(no transforms at all)".to_owned();
        }
        let mut items: Vec<String> = self
            .parents
            .iter()
            .take(MAX_FRAMES_LISTED)
            .map(|(f, p)| match p {
                Some(p) => format!("{f} (child of {p})"),
                None => format!("{f} (root)"),
            })
            .collect();
        if self.parents.len() > MAX_FRAMES_LISTED {
            items.push(format!("... {} more", self.parents.len() - MAX_FRAMES_LISTED));
        }
        items.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chain_meets_at_the_common_ancestor_and_a_second_parent_is_refused() {
        let mut tree = Tree::default();
        tree.edge("world", "base").unwrap();
        tree.edge("base", "tool0").unwrap();
        tree.edge("tool0", "ft_sensor").unwrap();
        tree.edge("world", "camera").unwrap();
        let (up_sensor, up_world) = tree.chain("camera", "ft_sensor").unwrap();
        assert_eq!(up_sensor, ["ft_sensor", "tool0", "base", "world"]);
        assert_eq!(up_world, ["camera", "world"]);
        assert_eq!(tree.edge("camera", "tool0"), Err("base".to_owned()));
        assert!(tree.chain("elsewhere", "ft_sensor").is_none());
        assert_eq!(frame_name("/world"), "world");
        assert!(tree.listing().contains("tool0 (child of base)"), "{}", tree.listing());
    }
}
