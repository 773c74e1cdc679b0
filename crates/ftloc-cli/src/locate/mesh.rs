//! `--tool-mesh FILE` with `--mesh-unit` and `--mesh-pose`: the tool's
//! surface constrains each contact's point (docs/locate.md, "The tool's
//! mesh"; the maths in docs/estimators.md).

use std::path::PathBuf;

use ftloc_core::ContactResult;
use ftloc_io::contact_json::{ContactJson, MeshContactJson};
use ftloc_mesh::{LoadedMesh, MeshConfig, MeshUnit, Source, locate_on_mesh};

use crate::warning::Warning;

/// The mesh flags of `ftloc locate`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct MeshArgs {
    /// The tool's surface mesh, STL (binary or ASCII) or OBJ, closed, outward winding: it turns each line of
    /// action into a point (also for contacts the wrench alone cannot fix) and constrains the others.
    #[arg(long, value_name = "FILE")]
    pub tool_mesh: Option<PathBuf>,
    /// The mesh file's length unit: m (default) or mm.
    #[arg(long, value_name = "UNIT", requires = "tool_mesh")]
    pub mesh_unit: Option<String>,
    /// The mesh's pose in the sensor frame, sensor_from_mesh, as X,Y,Z,QW,QX,QY,QZ (metres; default identity).
    #[arg(long, value_name = "POSE", requires = "tool_mesh", allow_hyphen_values = true)]
    pub mesh_pose: Option<String>,
}

impl MeshArgs {
    /// The mesh the flags name, loaded and checked; `None` without
    /// `--tool-mesh`.
    ///
    /// # Errors
    /// A bad unit or pose, a missing, unreadable, unknown or empty mesh
    /// file: one line naming the flag or the file.
    pub fn load(&self) -> anyhow::Result<Option<LoadedMesh>> {
        let Some(path) = &self.tool_mesh else {
            return Ok(None);
        };
        let unit: MeshUnit = self.mesh_unit.as_deref().unwrap_or("m").parse()?;
        let pose = match &self.mesh_pose {
            Some(text) => ftloc_mesh::parse_pose(text)?,
            None => nalgebra::Isometry3::identity(),
        };
        Ok(Some(ftloc_mesh::load_mesh(path, unit, &pose)?))
    }
}

/// [`apply`] to a whole locate report: its contacts, and the mesh's
/// warnings first among its warnings (stderr's and the JSON's); with
/// `--plot`, the mesh's outline for the contact pictures.
pub fn apply_to_report(mesh: &LoadedMesh, report: &mut super::LocateReport) {
    if let Some(plot) = report.plot.as_mut() {
        plot.mesh_outline = Some(crate::report::plot_mesh::MeshOutline::of(&mesh.mesh));
    }
    let name = report.json.log.as_ref().map_or(String::new(), |l| l.file.clone());
    let extra = apply(mesh, &report.results, &mut report.json.contacts, &name);
    report
        .warnings
        .splice(0..0, mesh.warnings.iter().map(Warning::from).chain(extra));
    report.set_json_warnings();
}

/// Each contact of `json` (in the order of `results`) on `mesh`: `point`,
/// `std`, `covariance` and `observable` from the mesh estimate when there
/// is one, `source`, `mesh` and the mesh flags always. Returns the
/// warnings (one when an event has no mean wrench to intersect).
pub fn apply(mesh: &LoadedMesh, results: &[ContactResult], json: &mut [ContactJson], name: &str) -> Vec<Warning> {
    let config = MeshConfig::default();
    let mut warnings = Vec::new();
    for (r, c) in results.iter().zip(json.iter_mut()) {
        let e = locate_on_mesh(&mesh.mesh, r, &config);
        if r.mean_wrench.is_none() && !r.estimate.observable() {
            warnings.push(Warning::new(
                "no_mean_wrench",
                format!(
                    "{name}: the event at t = {:.6} s has no mean wrench to intersect with the mesh",
                    r.t_start
                ),
            ));
        }
        let wrench_point = c.point;
        if let Some(fix) = e.fix {
            let fused = ContactJson::from_estimate(
                &ftloc_core::Estimate {
                    fix: Some(fix),
                    ..r.estimate
                },
                c.t_start,
                c.t_end,
                c.peak_force,
            );
            c.observable = true;
            c.point = fused.point;
            c.std = fused.std;
            c.covariance = fused.covariance;
        }
        c.flags.extend(e.flags.iter().map(|f| f.as_str().to_owned()));
        c.source = Some(e.source.as_str().to_owned());
        c.mesh = Some(MeshContactJson {
            inward_crossings: e.inward_crossings,
            normal: e.normal.map(Into::into),
            surface_chi_square: e.surface_chi_square,
            wrench_point: (e.source == Source::Fused).then_some(wrench_point).flatten(),
        });
    }
    warnings
}
