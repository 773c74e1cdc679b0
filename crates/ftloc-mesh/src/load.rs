//! Reading a mesh file into a [`ToolMesh`] in the sensor frame: STL (binary
//! or ASCII, `stl_io`) or OBJ (`tobj`), the unit and the pose
//! `sensor_from_mesh` applied at load, then the checks.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};

use crate::error::MeshError;
use crate::tool_mesh::ToolMesh;

/// Above this bounding-box diagonal (m) a tool mesh is taken for one in the
/// wrong unit.
pub const MAX_PLAUSIBLE_SIZE_M: f64 = 2.0;
/// Below this bounding-box diagonal (m) a tool mesh is taken for one in the
/// wrong unit.
pub const MIN_PLAUSIBLE_SIZE_M: f64 = 1e-3;
/// Farther than this (m) from the sensor's origin, the mesh is not the tool
/// on this sensor (a wrong unit or pose).
pub const MAX_PLAUSIBLE_DISTANCE_M: f64 = 2.0;

/// The length unit of the mesh file's coordinates (`--mesh-unit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MeshUnit {
    /// Metres (the default).
    #[default]
    Metre,
    /// Millimetres (most CAD exports).
    Millimetre,
}

impl MeshUnit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            MeshUnit::Metre => 1.0,
            MeshUnit::Millimetre => 1e-3,
        }
    }

    /// The flag's spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            MeshUnit::Metre => "m",
            MeshUnit::Millimetre => "mm",
        }
    }
}

impl std::str::FromStr for MeshUnit {
    type Err = MeshError;

    fn from_str(s: &str) -> Result<Self, MeshError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "m" => Ok(MeshUnit::Metre),
            "mm" => Ok(MeshUnit::Millimetre),
            _ => Err(MeshError::Unit(s.to_owned())),
        }
    }
}

/// Parses `X,Y,Z,QW,QX,QY,QZ` (metres; a quaternion, normalised here) into
/// the pose `sensor_from_mesh`.
///
/// # Errors
/// [`MeshError::Pose`] for anything else than seven finite numbers with a
/// non-zero quaternion.
pub fn parse_pose(text: &str) -> Result<Isometry3<f64>, MeshError> {
    let bad = || MeshError::Pose(text.to_owned());
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    let [x, y, z, qw, qx, qy, qz] = values[..] else {
        return Err(bad());
    };
    let q = Quaternion::new(qw, qx, qy, qz);
    if q.norm() < 1e-9 {
        return Err(bad());
    }
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// A mesh read from a file, with what is doubtful about it.
#[derive(Debug, Clone)]
pub struct LoadedMesh {
    /// The mesh in the sensor frame (metres).
    pub mesh: ToolMesh,
    /// Warnings, each naming the file: implausible size or distance, not
    /// closed.
    pub warnings: Vec<MeshWarning>,
}

/// Reads `path` (`.stl`, binary or ASCII, or `.obj`), scales it by `unit`,
/// moves it by `sensor_from_mesh` and checks it.
///
/// # Errors
/// An unreadable or unknown file, one the reader refuses, a non-finite
/// vertex, no triangle with an area: [`MeshError`], naming the file.
pub fn load_mesh(path: &Path, unit: MeshUnit, sensor_from_mesh: &Isometry3<f64>) -> Result<LoadedMesh, MeshError> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let read_error = |error| MeshError::Read {
        path: path.to_owned(),
        error,
    };
    let (vertices, triangles) = match extension.as_str() {
        "stl" => {
            let mut file = BufReader::new(File::open(path).map_err(read_error)?);
            let mesh = stl_io::read_stl(&mut file).map_err(|e| parse_error(path, "STL", e))?;
            let vertices: Vec<[f64; 3]> = mesh.vertices.iter().map(|v| v.0.map(f64::from)).collect();
            let triangles: Vec<[u32; 3]> = mesh.faces.iter().map(|f| f.vertices.map(|i| i as u32)).collect();
            (vertices, triangles)
        }
        "obj" => {
            let mut file = BufReader::new(File::open(path).map_err(read_error)?);
            let options = tobj::LoadOptions {
                triangulate: true,
                ..Default::default()
            };
            // Materials are not needed: none is loaded.
            let (models, _) = tobj::load_obj_buf(&mut file, &options, |_| Err(tobj::LoadError::OpenFileFailed))
                .map_err(|e| parse_error(path, "OBJ", e))?;
            let mut vertices = Vec::new();
            let mut triangles = Vec::new();
            for model in &models {
                let offset = vertices.len() as u32;
                let m = &model.mesh;
                vertices.extend(m.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]].map(f64::from)));
                triangles.extend(
                    m.indices
                        .chunks_exact(3)
                        .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
                );
            }
            (vertices, triangles)
        }
        _ => {
            return Err(MeshError::Format {
                path: path.to_owned(),
                extension,
            });
        }
    };
    if let Some(vertex) = vertices.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
        return Err(MeshError::NonFinite {
            path: path.to_owned(),
            vertex,
        });
    }
    let scale = unit.metres();
    let points: Vec<Point3<f64>> = vertices
        .iter()
        .map(|v| sensor_from_mesh * Point3::new(v[0] * scale, v[1] * scale, v[2] * scale))
        .collect();
    let mesh = ToolMesh::new(points, triangles).ok_or_else(|| MeshError::Empty { path: path.to_owned() })?;
    let warnings = check(&mesh, path, unit);
    Ok(LoadedMesh { mesh, warnings })
}

fn parse_error(path: &Path, format: &'static str, e: impl std::fmt::Display) -> MeshError {
    MeshError::Parse {
        path: path.to_owned(),
        line: std::fs::read(path).ok().and_then(|bytes| line_at_fault(&bytes, format)),
        format,
        reason: e.to_string().replace('\n', " "),
    }
}

/// The first line (from 1) of a text mesh that its reader must refuse, for
/// the message: an ASCII STL `vertex` or `facet normal` line without three
/// numbers; an OBJ `v` line without three numbers or an `f` line with an
/// index that is not a vertex. `None` when no line is (a binary STL, or a
/// fault of the whole file).
fn line_at_fault(bytes: &[u8], format: &str) -> Option<usize> {
    let text = std::str::from_utf8(bytes).ok()?;
    let numbers = |rest: &str, n: usize| {
        let parts: Vec<&str> = rest.split_whitespace().collect();
        parts.len() >= n && parts[..n].iter().all(|p| p.parse::<f64>().is_ok_and(f64::is_finite))
    };
    if format == "STL" {
        return text
            .lines()
            .position(|l| {
                let l = l.trim();
                l.strip_prefix("vertex ")
                    .or_else(|| l.strip_prefix("facet normal "))
                    .is_some_and(|rest| !numbers(rest, 3))
                    || l == "vertex"
            })
            .map(|i| i + 1);
    }
    let vertices = text.lines().filter(|l| l.trim_start().starts_with("v ")).count() as i64;
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            if let Some(rest) = l.strip_prefix("v ") {
                return !numbers(rest, 3);
            }
            let Some(rest) = l.strip_prefix("f ") else {
                return false;
            };
            let indices: Vec<Option<i64>> = rest
                .split_whitespace()
                .map(|c| c.split('/').next().and_then(|i| i.parse().ok()))
                .collect();
            indices.len() < 3
                || indices
                    .iter()
                    .any(|i| i.is_none_or(|i| i == 0 || i > vertices || i < -vertices))
        })
        .map(|i| i + 1)
}

/// The warnings about a loaded mesh: its size, its distance, whether it is
/// closed.
fn check(mesh: &ToolMesh, path: &Path, unit: MeshUnit) -> Vec<MeshWarning> {
    let file = path.display().to_string();
    let mut out = Vec::new();
    let size_m = mesh.size_m();
    if !(MIN_PLAUSIBLE_SIZE_M..=MAX_PLAUSIBLE_SIZE_M).contains(&size_m) {
        out.push(MeshWarning::ImplausibleSize {
            file: file.clone(),
            size_m,
            unit,
        });
    }
    let distance_m = mesh.distance_from_origin_m();
    if distance_m > MAX_PLAUSIBLE_DISTANCE_M {
        out.push(MeshWarning::FarFromSensor {
            file: file.clone(),
            distance_m,
        });
    }
    if let Some(open_edges) = mesh.open_edges() {
        out.push(MeshWarning::NotClosed { file, open_edges });
    }
    out
}

/// What is doubtful about a loaded mesh (its text names the file; no
/// command-line flags: the caller adds its own advice).
#[derive(Debug, Clone, PartialEq)]
pub enum MeshWarning {
    /// A bounding box larger than [`MAX_PLAUSIBLE_SIZE_M`] or smaller than
    /// [`MIN_PLAUSIBLE_SIZE_M`] across: the unit is likely wrong.
    ImplausibleSize {
        /// The mesh file.
        file: String,
        /// The bounding box's diagonal (m).
        size_m: f64,
        /// The unit it was read in.
        unit: MeshUnit,
    },
    /// The mesh lies more than [`MAX_PLAUSIBLE_DISTANCE_M`] from the
    /// sensor's origin: a wrong pose or unit.
    FarFromSensor {
        /// The mesh file.
        file: String,
        /// Its distance from the sensor's origin (m).
        distance_m: f64,
    },
    /// Edges with other than two triangles (holes, loose triangles).
    NotClosed {
        /// The mesh file.
        file: String,
        /// How many such edges.
        open_edges: usize,
    },
}

impl MeshWarning {
    /// A stable snake_case name of the case, for machine-readable output.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::ImplausibleSize { .. } => "mesh_size",
            Self::FarFromSensor { .. } => "mesh_far_from_sensor",
            Self::NotClosed { .. } => "mesh_not_closed",
        }
    }

    /// The other unit, for the advice of [`Self::ImplausibleSize`].
    pub fn other_unit(unit: MeshUnit) -> MeshUnit {
        match unit {
            MeshUnit::Metre => MeshUnit::Millimetre,
            MeshUnit::Millimetre => MeshUnit::Metre,
        }
    }
}

impl std::fmt::Display for MeshWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::ImplausibleSize { file, size_m, unit } => write!(
                f,
                "{file}: the mesh is {size_m:.3e} m across (read in {}), not the size of a tool: its unit may be \
                 wrong ({} instead?)",
                unit.as_str(),
                Self::other_unit(*unit).as_str()
            ),
            Self::FarFromSensor { file, distance_m } => write!(
                f,
                "{file}: the mesh is {distance_m:.3} m from the sensor's origin: check its pose (sensor_from_mesh) \
                 and its unit"
            ),
            Self::NotClosed { file, open_edges } => write!(
                f,
                "{file}: the mesh is not closed ({open_edges} edge(s) with other than two triangles): the inward \
                 side of its surface follows the triangles' winding, and lines through a hole find no contact; close \
                 it in the CAD tool"
            ),
        }
    }
}
