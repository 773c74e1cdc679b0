//! The tool's surface: triangles with outward normals in a bounding-volume
//! hierarchy (parry3d-f64), and the two queries the estimators need: where
//! a line crosses the surface, and the surface point nearest a point.

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};
use parry3d_f64::query::{PointQuery as _, Ray};
use parry3d_f64::shape::{CompositeShapeRef, TriMesh};

/// Most crossings of one line that [`ToolMesh::line_hits`] reports.
pub const MAX_LINE_HITS: usize = 64;

/// A closed (or open) triangle surface in the sensor frame, metres.
#[derive(Debug, Clone)]
pub struct ToolMesh {
    trimesh: TriMesh,
    /// Unit outward normal of each triangle (zero for a degenerate one).
    normals: Vec<Vector3<f64>>,
    /// Edges not shared by exactly two triangles.
    open_edges: usize,
}

/// One crossing of a line with the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineHit {
    /// The crossing point (m).
    pub point: Point3<f64>,
    /// Its signed distance along the line from the line's point (m).
    pub s_m: f64,
    /// The triangle crossed.
    pub triangle: u32,
    /// The triangle's unit outward normal.
    pub normal: Vector3<f64>,
}

impl LineHit {
    /// Whether a force along `direction` pushes into the surface here
    /// (`direction · n_outward < 0`).
    pub fn is_inward(&self, direction: &Vector3<f64>) -> bool {
        direction.dot(&self.normal) < 0.0
    }
}

impl ToolMesh {
    /// The mesh of `triangles` (indices into `vertices`, metres). The
    /// outward side is the one the triangles' winding (counter-clockwise
    /// seen from outside) gives; a closed mesh wound the other way (negative
    /// volume) is turned. `None` when no triangle has an area.
    pub fn new(vertices: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Option<Self> {
        let n = vertices.len() as u32;
        let triangles: Vec<[u32; 3]> = triangles
            .into_iter()
            .filter(|t| t.iter().all(|i| *i < n))
            .filter(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                (b - a).cross(&(c - a)).norm() > 0.0
            })
            .collect();
        if triangles.is_empty() {
            return None;
        }
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let open_edges = edges.values().filter(|c| **c != 2).count();
        let volume: f64 = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize].coords);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum();
        let sign = if open_edges == 0 && volume < 0.0 { -1.0 } else { 1.0 };
        let normals = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                (b - a).cross(&(c - a)).normalize() * sign
            })
            .collect();
        let trimesh = TriMesh::new(vertices, triangles).ok()?;
        Some(Self {
            trimesh,
            normals,
            open_edges,
        })
    }

    /// The vertices (m, sensor frame).
    pub fn vertices(&self) -> &[Point3<f64>] {
        self.trimesh.vertices()
    }

    /// The triangles, indices into [`Self::vertices`], in the order of
    /// [`Self::normal`].
    pub fn triangles(&self) -> &[[u32; 3]] {
        self.trimesh.indices()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.normals.len()
    }

    /// The unit outward normal of triangle `i`.
    pub fn normal(&self, i: u32) -> Vector3<f64> {
        self.normals[i as usize]
    }

    /// The edges not shared by exactly two triangles, `None` when there are
    /// none (the mesh is closed).
    pub fn open_edges(&self) -> Option<usize> {
        (self.open_edges > 0).then_some(self.open_edges)
    }

    /// The bounding box's diagonal (m).
    pub fn size_m(&self) -> f64 {
        let aabb = self.trimesh.local_aabb();
        (aabb.maxs - aabb.mins).norm()
    }

    /// Distance (m) from the frame's origin to the bounding box (0 inside).
    pub fn distance_from_origin_m(&self) -> f64 {
        self.trimesh
            .local_aabb()
            .distance_to_local_point(&Point3::origin(), true)
    }

    /// Every crossing of the line `point + s direction` (unit `direction`)
    /// with the surface, in increasing `s`, at most [`MAX_LINE_HITS`]:
    /// repeated ray casts through the BVH from beyond the mesh's bounding
    /// sphere, each from just past the last crossing.
    pub fn line_hits(&self, point: &Point3<f64>, direction: &Vector3<f64>) -> Vec<LineHit> {
        let aabb = self.trimesh.local_aabb();
        let centre = aabb.center();
        let radius = 0.5 * (aabb.maxs - aabb.mins).norm();
        let mut out = Vec::new();
        if !(radius.is_finite() && direction.iter().all(|x| x.is_finite())) {
            return out;
        }
        let s_centre = (centre - point).dot(direction);
        // Past the line's distance from the centre no crossing can be.
        if (point + direction * s_centre - centre).norm() > radius {
            return out;
        }
        let margin = 1e-6 * radius.max(1e-3);
        let step = 1e-9 * radius.max(1e-3);
        let mut s = s_centre - radius - margin;
        let s_end = s_centre + radius + margin;
        let shape = CompositeShapeRef(&self.trimesh);
        while out.len() < MAX_LINE_HITS && s < s_end {
            let ray = Ray::new(point + direction * s, *direction);
            let Some((triangle, hit)) = shape.cast_local_ray_and_get_normal(&ray, s_end - s, false) else {
                break;
            };
            let s_hit = s + hit.time_of_impact;
            out.push(LineHit {
                point: point + direction * s_hit,
                s_m: s_hit,
                triangle,
                normal: self.normal(triangle),
            });
            s = s_hit + step;
        }
        out
    }

    /// The surface point nearest `p` and its triangle.
    pub fn project(&self, p: &Point3<f64>) -> (Point3<f64>, u32) {
        let (triangle, (projection, _)) = CompositeShapeRef(&self.trimesh).project_local_point_and_get_feature(p);
        (projection.point, triangle)
    }
}
