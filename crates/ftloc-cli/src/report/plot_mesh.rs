//! The tool mesh's outline in the contact pictures of `ftloc locate --plot
//! DIR --tool-mesh FILE`: for each of the XOY, XOZ and YOZ planes, the
//! mesh's silhouette seen along the third axis, as 2-D segments. An edge
//! is on the silhouette when the triangles that share it face opposite
//! ways along that axis (one towards the viewer, the other away or edge-on)
//! or when it bounds an open mesh. It is computed once per run; each
//! picture clips it to its panels.

use std::collections::HashMap;

use ftloc_mesh::ToolMesh;

/// The planes of the contact pictures, as axis pairs (x = 0, y = 1, z = 2).
pub const PLANES: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];

/// A normal's component along the viewing axis below this counts as
/// edge-on.
const EDGE_ON: f64 = 1e-9;

/// The mesh's silhouette on each plane of [`PLANES`]: segments (m).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshOutline {
    /// Per plane, the projected silhouette edges `[(a0, b0), (a1, b1)]`.
    pub planes: [Vec<[(f64, f64); 2]>; 3],
}

impl MeshOutline {
    /// The silhouettes of `mesh` (sensor frame).
    pub fn of(mesh: &ToolMesh) -> Self {
        let vertices = mesh.vertices();
        let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
        for (t, tri) in mesh.triangles().iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                edges.entry((a.min(b), a.max(b))).or_default().push(t as u32);
            }
        }
        let mut sorted: Vec<(&(u32, u32), &Vec<u32>)> = edges.iter().collect();
        // The same segments in the same order whatever the hash.
        sorted.sort_by_key(|(e, _)| **e);
        let mut planes: [Vec<[(f64, f64); 2]>; 3] = Default::default();
        for (plane, (a, b)) in planes.iter_mut().zip(PLANES) {
            let view = 3 - a - b;
            let facing = |t: u32| {
                let n = mesh.normal(t)[view];
                if n > EDGE_ON {
                    1
                } else if n < -EDGE_ON {
                    -1
                } else {
                    0
                }
            };
            for &(&(i, j), triangles) in &sorted {
                let first = facing(triangles[0]);
                let silhouette = triangles.len() == 1 || triangles.iter().any(|&t| facing(t) != first);
                if !silhouette {
                    continue;
                }
                let (p, q) = (vertices[i as usize], vertices[j as usize]);
                let segment = [(p[a], p[b]), (q[a], q[b])];
                if (segment[0].0 - segment[1].0).hypot(segment[0].1 - segment[1].1) > 0.0 {
                    plane.push(segment);
                }
            }
        }
        Self { planes }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Point3;

    use super::*;

    /// A closed box `[0, 0.02] × [0, 0.01] × [0, 0.1]` (m), outward winding.
    fn block() -> ToolMesh {
        let (x, y, z) = (0.02, 0.01, 0.1);
        let v: Vec<Point3<f64>> = (0..8)
            .map(|i| {
                Point3::new(
                    if i & 1 != 0 { x } else { 0.0 },
                    if i & 2 != 0 { y } else { 0.0 },
                    if i & 4 != 0 { z } else { 0.0 },
                )
            })
            .collect();
        let quads = [
            [0, 2, 3, 1], // z = 0, facing -z
            [4, 5, 7, 6], // z = z, facing +z
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = y
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = x
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        ToolMesh::new(v, triangles).unwrap()
    }

    #[test]
    fn a_box_projects_to_its_rectangle_on_each_plane() {
        let outline = MeshOutline::of(&block());
        let half = [(0.02, 0.01), (0.02, 0.1), (0.01, 0.1)];
        for (segments, (w, h)) in outline.planes.iter().zip(half) {
            // The four edges of the near face and the four of the far one,
            // on top of each other; no face diagonal.
            assert_eq!(segments.len(), 8, "{segments:?}");
            for [p, q] in segments {
                let on_border = |(u, v): (f64, f64)| [u, w - u, v, h - v].iter().any(|d| d.abs() < 1e-12);
                assert!(on_border(*p) && on_border(*q), "{p:?} {q:?}");
                let horizontal = (p.1 - q.1).abs() < 1e-12;
                let vertical = (p.0 - q.0).abs() < 1e-12;
                assert!(horizontal || vertical, "a diagonal: {p:?} {q:?}");
            }
        }
    }
}
