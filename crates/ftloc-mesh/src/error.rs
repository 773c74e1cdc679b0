//! Errors of loading a mesh.

use std::path::PathBuf;

/// Why a mesh could not be used. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be opened or read.
    #[error("{path}: cannot read the mesh: {error}; check the path given to --tool-mesh")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The file's extension is neither STL nor OBJ.
    #[error("{path}: unknown mesh format {extension:?}; give an .stl (binary or ASCII) or .obj file")]
    Format {
        /// The file.
        path: PathBuf,
        /// Its extension.
        extension: String,
    },
    /// The reader refused the file's content.
    #[error("{path}: {}not a valid {format} file: {reason}; export the tool's mesh again as {format}", line.map_or(String::new(), |l| format!("line {l}: ")))]
    Parse {
        /// The file.
        path: PathBuf,
        /// The first line (from 1) found at fault, when one is.
        line: Option<usize>,
        /// `STL` or `OBJ`.
        format: &'static str,
        /// The reader's message.
        reason: String,
    },
    /// The file has no triangle with an area.
    #[error("{path}: the mesh has no triangles (or only degenerate ones); give the tool's surface mesh")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// A vertex coordinate is not finite.
    #[error("{path}: vertex {vertex} has a non-finite coordinate; repair the mesh")]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// Index (from 0) of the vertex.
        vertex: usize,
    },
    /// `--mesh-unit` is neither `m` nor `mm`.
    #[error("--mesh-unit {0:?} is unknown; use --mesh-unit m or --mesh-unit mm")]
    Unit(String),
    /// `--mesh-pose` is not seven numbers with a non-zero quaternion.
    #[error(
        "--mesh-pose {0:?} is not X,Y,Z,QW,QX,QY,QZ (metres, a non-zero quaternion); e.g. --mesh-pose 0,0,0.05,1,0,0,0"
    )]
    Pose(String),
}
