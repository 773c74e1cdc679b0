//! Seeded simulations of a box tool: straight pushes (not observable
//! geometry-free) located on the mesh, turning pushes fused with it; NEES
//! against chi-square bounds. The box mesh is built here, independently of
//! any writer.

use ftloc_core::pipeline::{LocateConfig, locate_all};
use ftloc_mesh::{MeshConfig, Source, ToolMesh, locate_on_mesh};
use ftloc_sim::{ContactSpec, EventSpec, ForceProfile, Scenario, Site, Tool, simulate};
use nalgebra::{Matrix2, Matrix3x2, Point3, Vector3};

const HALF: [f64; 3] = [0.04, 0.03, 0.05];
const CENTRE_Z: f64 = 0.08;

/// The box as 12 triangles wound counter-clockwise seen from outside.
fn box_mesh() -> ToolMesh {
    let mut vertices = Vec::new();
    for i in 0..8 {
        let s = |bit: usize| if i & (1 << bit) != 0 { 1.0 } else { -1.0 };
        vertices.push(Point3::new(s(0) * HALF[0], s(1) * HALF[1], CENTRE_Z + s(2) * HALF[2]));
    }
    // Faces as quads (outward by the right-hand rule), split in two.
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let mut triangles = Vec::new();
    for q in quads {
        triangles.push([q[0], q[1], q[2]]);
        triangles.push([q[0], q[2], q[3]]);
    }
    ToolMesh::new(vertices, triangles).expect("box")
}

fn scenario(cone_deg: f64) -> Scenario {
    let tool = Tool::BoxGripper {
        half_extents_m: Vector3::from(HALF),
        centre_z_m: CENTRE_Z,
    };
    let mut s = Scenario::by_name("press").unwrap();
    // Cross-talk is a calibration error no noise model covers: off, as in
    // the robot logs.
    s.sensor.cross_talk = 0.0;
    let sites = [
        (0, true, 0.2, 0.3, 10.0),
        (1, false, -0.5, 0.4, 8.0),
        (2, true, -0.4, 0.5, 12.0),
        (0, false, 0.6, -0.7, 9.0),
        (1, true, 0.1, 0.8, 11.0),
    ];
    s.events = sites
        .iter()
        .map(|(axis, positive, u, v, f)| {
            let site = Site::Face {
                axis: *axis,
                positive: *positive,
                u: *u,
                v: *v,
            };
            EventSpec::single(
                ForceProfile::press(*f),
                ContactSpec::at_site(&tool, &site, "face").unwrap().with_cone(cone_deg),
            )
        })
        .collect();
    s.tool = tool;
    s
}

/// NEES of each contact's mesh estimate of `source` against the truth:
/// `(full 3-dof, in the tangent plane 2-dof)`.
fn run(cone_deg: f64, seeds: std::ops::RangeInclusive<u64>, source: Source) -> Vec<(f64, f64)> {
    let mesh = box_mesh();
    let mut out = Vec::new();
    for seed in seeds {
        let sim = simulate(&scenario(cone_deg), seed).unwrap();
        let results = locate_all(&sim.samples, &LocateConfig::default()).unwrap();
        assert_eq!(results.len(), sim.truth.events.len(), "seed {seed}");
        for (r, t) in results.iter().zip(&sim.truth.events) {
            assert_eq!(r.estimate.observable(), cone_deg > 0.0, "seed {seed}");
            let e = locate_on_mesh(&mesh, r, &MeshConfig::default());
            assert_eq!(e.source, source, "seed {seed} event {}: {e:?}", t.index);
            assert!(e.flags.is_empty(), "seed {seed}: {e:?}");
            let (p, c, n) = (e.point().unwrap(), e.covariance().unwrap(), e.normal.unwrap());
            let err = p - Point3::from(t.point_in_sensor);
            let full = err.dot(&(c.try_inverse().unwrap() * err));
            let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            let t1 = n.cross(&helper).normalize();
            let basis = Matrix3x2::from_columns(&[t1, n.cross(&t1)]);
            let e2 = basis.transpose() * err;
            let c2: Matrix2<f64> = basis.transpose() * c * basis;
            out.push((full, e2.dot(&(c2.try_inverse().unwrap() * e2))));
        }
    }
    out
}

/// The 99.9 % band of the mean of `k` chi-square(`dof`) draws
/// (normal approximation of the mean: variance `2 dof / k`).
fn mean_band(dof: f64, k: usize) -> (f64, f64) {
    let half = 3.29 * (2.0 * dof / k as f64).sqrt();
    (dof - half, dof + half)
}

fn check(nees: &[(f64, f64)], what: &str) {
    let k = nees.len();
    let mean2 = nees.iter().map(|n| n.1).sum::<f64>() / k as f64;
    let mean3 = nees.iter().map(|n| n.0).sum::<f64>() / k as f64;
    let (lo, hi) = mean_band(2.0, k);
    eprintln!("{what}: {k} contacts, mean NEES in the plane {mean2:.3} (band {lo:.2}-{hi:.2}), 3-dof {mean3:.3}");
    assert!(
        mean2 > lo && mean2 < hi,
        "{what}: mean 2-dof NEES {mean2} outside {lo}-{hi}"
    );
    // The surface fixes the normal part: the full NEES is the in-plane one
    // plus a small share.
    assert!(
        mean3 >= mean2 - 1e-9 && mean3 < hi + 1.0,
        "{what}: mean 3-dof NEES {mean3}"
    );
}

#[test]
fn straight_pushes_are_located_on_the_mesh_with_honest_covariance() {
    let nees = run(0.0, 1..=16, Source::Mesh);
    check(&nees, "straight pushes (mesh)");
}

#[test]
fn turning_pushes_are_fused_with_the_mesh_with_honest_covariance() {
    let nees = run(15.0, 1..=16, Source::Fused);
    check(&nees, "turning pushes (fused)");
}
