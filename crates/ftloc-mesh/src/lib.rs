//! The tool's mesh for ftloc: load an STL or OBJ file, intersect each
//! contact's line of action with it, and fuse the geometry-free estimate
//! with the surface (the maths: docs/estimators.md, "On the tool's mesh").
//!
//! * [`load`]: [`load_mesh`] reads STL (binary or ASCII, with `stl_io`) or
//!   OBJ (with `tobj`), applies the unit and the pose `sensor_from_mesh`,
//!   and checks the result (empty, metres or micrometres across, not
//!   closed).
//! * [`tool_mesh`]: [`ToolMesh`], the triangles with outward normals and a
//!   bounding-volume hierarchy; every crossing of a line with the surface
//!   ([`ToolMesh::line_hits`]) and the nearest surface point
//!   ([`ToolMesh::project`]).
//! * [`on_mesh`]: [`locate_on_mesh`], pure functions of a
//!   [`ftloc_core::ContactResult`]: the point where the line enters the
//!   surface with its covariance from the line's (a point also when the
//!   force did not turn), or the geometry-free point constrained to the
//!   surface (fused), or the flag that it is off the surface.
//!
//! # Why parry3d-f64 0.25
//! The geometric queries (BVH, ray casts, point projection) are
//! `parry3d-f64`'s. Its releases from 0.26 on are built on `glam`; 0.25.3
//! is the last one built on `nalgebra` 0.34, the version the workspace
//! uses, so points and vectors cross the boundary without conversion and
//! no second linear-algebra crate is compiled. It builds with Rust 1.95.

pub mod error;
pub mod load;
pub mod on_mesh;
pub mod tool_mesh;

pub use error::MeshError;
pub use load::{LoadedMesh, MeshUnit, MeshWarning, load_mesh, parse_pose};
pub use on_mesh::{MeshConfig, MeshEstimate, MeshFlag, Source, locate_on_mesh};
pub use tool_mesh::{LineHit, ToolMesh};
