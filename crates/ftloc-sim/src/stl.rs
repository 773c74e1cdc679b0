//! The tool's mesh as a binary STL file (`ftloc simulate` writes
//! `tool.stl` beside the log for tools with a mesh:
//! [`crate::Tool::surface_mesh`]).

use std::io::Write;

/// Writes the triangles (indices into `vertices`, metres) as binary STL,
/// each with its normal from the winding.
///
/// # Errors
/// The writer's I/O error.
pub fn write_binary_stl(out: &mut dyn Write, vertices: &[[f64; 3]], triangles: &[[u32; 3]]) -> std::io::Result<()> {
    let f32s = |v: [f64; 3]| stl_io::Vector::new(v.map(|x| x as f32));
    let mesh: Vec<stl_io::Triangle> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| nalgebra::Vector3::from(vertices[i as usize]));
            let n = (b - a).cross(&(c - a)).normalize();
            stl_io::Triangle {
                normal: f32s([n.x, n.y, n.z]),
                vertices: [a, b, c].map(|v| f32s([v.x, v.y, v.z])),
            }
        })
        .collect();
    stl_io::write_stl(&mut &mut *out, mesh.iter())
}
