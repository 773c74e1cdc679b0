//! The mesh's loading and queries on small meshes made here: STL (binary,
//! ASCII) and OBJ give the same mesh, winding and closure are found, the
//! line's crossings and their inward side, the first-order covariance of
//! the line's entry point against a Monte Carlo of the wrench, and the
//! ambiguity of a concave tool.

mod support;
use support::straight_push;

use ftloc_core::{ContactResult, LineOfAction, PointFix, Wrench};
use ftloc_mesh::on_mesh::line_point_covariance;
use ftloc_mesh::{MeshConfig, MeshFlag, MeshUnit, Source, ToolMesh, load_mesh, locate_on_mesh, parse_pose};
use ftloc_seeded::SplitMix64;
use nalgebra::{Isometry3, Matrix3, Matrix6, Point3, Vector3, Vector6};

/// The 12 triangles of an axis-aligned box from `lo` to `hi`, outward.
fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> Vec<[[f64; 3]; 3]> {
    let c = |i: usize| {
        [
            if i & 1 != 0 { hi[0] } else { lo[0] },
            if i & 2 != 0 { hi[1] } else { lo[1] },
            if i & 4 != 0 { hi[2] } else { lo[2] },
        ]
    };
    let quads = [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ];
    quads
        .iter()
        .flat_map(|q| [[c(q[0]), c(q[1]), c(q[2])], [c(q[0]), c(q[2]), c(q[3])]])
        .collect()
}

fn to_mesh(triangles: &[[[f64; 3]; 3]]) -> ToolMesh {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for t in triangles {
        let mut idx = [0u32; 3];
        for (k, p) in t.iter().enumerate() {
            let i = vertices
                .iter()
                .position(|v: &Point3<f64>| v.coords == Vector3::from(*p));
            idx[k] = i.unwrap_or_else(|| {
                vertices.push(Point3::from(*p));
                vertices.len() - 1
            }) as u32;
        }
        indices.push(idx);
    }
    ToolMesh::new(vertices, indices).unwrap()
}

fn write_binary(path: &std::path::Path, triangles: &[[[f64; 3]; 3]]) {
    let v = |p: [f64; 3]| stl_io::Vector::new(p.map(|x| x as f32));
    let mesh: Vec<stl_io::Triangle> = triangles
        .iter()
        .map(|t| stl_io::Triangle {
            normal: v([0.0, 0.0, 0.0]),
            vertices: t.map(v),
        })
        .collect();
    stl_io::write_stl(&mut std::fs::File::create(path).unwrap(), mesh.iter()).unwrap();
}

fn write_ascii(path: &std::path::Path, triangles: &[[[f64; 3]; 3]], scale: f64) {
    let mut s = String::from("solid t\n");
    for t in triangles {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for p in t {
            s.push_str(&format!("vertex {} {} {}\n", p[0] * scale, p[1] * scale, p[2] * scale));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid t\n");
    std::fs::write(path, s).unwrap();
}

#[test]
fn binary_and_ascii_stl_and_obj_load_the_same_closed_box_and_a_reversed_one_is_turned() {
    let dir = tempfile::tempdir().unwrap();
    let tris = cuboid([-0.02, -0.01, 0.05], [0.02, 0.01, 0.09]);
    write_binary(&dir.path().join("b.stl"), &tris);
    write_ascii(&dir.path().join("a.stl"), &tris, 1e3);
    let reversed: Vec<_> = tris.iter().map(|t| [t[0], t[2], t[1]]).collect();
    write_binary(&dir.path().join("r.stl"), &reversed);
    // OBJ with shared vertices (its indices make the closure).
    let mesh_obj = {
        let mut text = String::new();
        let mut vertices: Vec<[f64; 3]> = Vec::new();
        let mut faces = Vec::new();
        for t in &tris {
            let mut f = [0usize; 3];
            for (k, p) in t.iter().enumerate() {
                f[k] = vertices.iter().position(|v| v == p).unwrap_or_else(|| {
                    vertices.push(*p);
                    vertices.len() - 1
                }) + 1;
            }
            faces.push(f);
        }
        for v in &vertices {
            text.push_str(&format!("v {} {} {}\n", v[0], v[1], v[2]));
        }
        for f in &faces {
            text.push_str(&format!("f {} {} {}\n", f[0], f[1], f[2]));
        }
        text
    };
    std::fs::write(dir.path().join("o.obj"), mesh_obj).unwrap();
    let id = Isometry3::identity();
    let load = |name: &str, unit| load_mesh(&dir.path().join(name), unit, &id).unwrap();
    let down = Vector3::new(0.0, 0.0, -1.0);
    let from = Point3::new(0.005, 0.002, 0.0);
    for (name, unit) in [
        ("b.stl", MeshUnit::Metre),
        ("a.stl", MeshUnit::Millimetre),
        ("r.stl", MeshUnit::Metre),
        ("o.obj", MeshUnit::Metre),
    ] {
        let loaded = load(name, unit);
        assert!(loaded.warnings.is_empty(), "{name}: {:?}", loaded.warnings);
        assert_eq!(loaded.mesh.triangle_count(), 12, "{name}");
        assert!(loaded.mesh.open_edges().is_none(), "{name}");
        // A push down the z axis enters through the top face (+z, outward +z).
        let hits = loaded.mesh.line_hits(&from, &down);
        assert_eq!(hits.len(), 2, "{name}: {hits:?}");
        let first = hits[0];
        assert!(
            (first.point.z - 0.09).abs() < 1e-7 && first.is_inward(&down),
            "{name}: {first:?}"
        );
        assert!((first.normal - Vector3::z()).norm() < 1e-6, "{name}: {first:?}");
        assert!(
            !hits[1].is_inward(&down) && (hits[1].point.z - 0.05).abs() < 1e-7,
            "{name}: {hits:?}"
        );
    }
    // The pose moves the mesh: 10 mm up and turned 90° about z.
    let pose = parse_pose("0,0,0.01,0.7071067811865476,0,0,0.7071067811865476").unwrap();
    let moved = load_mesh(&dir.path().join("b.stl"), MeshUnit::Metre, &pose)
        .unwrap()
        .mesh;
    let hits = moved.line_hits(&Point3::new(0.015, 0.0, 0.0), &down);
    assert!(
        hits.is_empty(),
        "x = 15 mm is outside the turned box (half width 10 mm along x): {hits:?}"
    );
    let hits = moved.line_hits(&Point3::new(0.005, 0.015, 0.0), &down);
    assert!((hits[0].point.z - 0.1).abs() < 1e-7, "{hits:?}");
    assert!(parse_pose("0,0,0,1,0,0").is_err() && parse_pose("0,0,0,0,0,0,0").is_err());
    assert!(parse_pose("0,0,nan,1,0,0,0").is_err());
}

#[test]
fn the_entry_points_covariance_matches_a_monte_carlo_of_the_mean_wrench() {
    let mesh = to_mesh(&cuboid([-0.04, -0.03, 0.03], [0.04, 0.03, 0.13]));
    let point = Point3::new(0.04, 0.006, 0.095);
    // Oblique to the face, so that the in-plane motion is not just the line's.
    let force = Vector3::new(-8.0, 3.0, -2.0);
    let sd = Vector6::new(0.05, 0.05, 0.06, 0.002, 0.002, 0.0015);
    let noise = Matrix6::from_diagonal(&sd.component_mul(&sd));
    let contact = straight_push(point, force, noise);
    let e = locate_on_mesh(&mesh, &contact, &MeshConfig::default());
    assert_eq!(e.source, Source::Mesh);
    assert!((e.point().unwrap() - point).norm() < 1e-9);
    let mean = contact.mean_wrench.unwrap();
    let predicted = line_point_covariance(&mean, &point, &Vector3::x(), &force.normalize(), 0.0).unwrap();
    let mut g = SplitMix64::new(7);
    let draws = 4000;
    let mut sum = Vector3::zeros();
    let mut outer = Matrix3::zeros();
    for _ in 0..draws {
        let d = Vector6::from_fn(|i, _| sd[i] * g.gaussian());
        let w = Wrench::from_vector(&(mean.wrench.to_vector() + d));
        let line = LineOfAction::from_wrench(&w).unwrap();
        let hit = mesh.line_hits(&line.point, &line.direction)[0];
        let x = hit.point - point;
        sum += x;
        outer += x * x.transpose();
    }
    let m = sum / draws as f64;
    let empirical = outer / draws as f64 - m * m.transpose();
    // Each variance to within 4 standard errors of a sample variance
    // (relative sd sqrt(2/n) = 2.2 %), plus the first-order model's own error.
    for i in 0..3 {
        let (p, q) = (predicted[(i, i)], empirical[(i, i)]);
        if p < 1e-18 {
            assert!(q < 1e-16, "axis {i}: predicted {p}, empirical {q}");
            continue;
        }
        assert!((q / p - 1.0).abs() < 0.1, "axis {i}: predicted {p:e}, empirical {q:e}");
    }
}

#[test]
fn two_fingers_make_a_push_ambiguous_and_a_miss_is_flagged() {
    // A two-finger gripper: two closed boxes 20 mm apart along x.
    let mut tris = cuboid([-0.03, -0.01, 0.05], [-0.01, 0.01, 0.1]);
    tris.extend(cuboid([0.01, -0.01, 0.05], [0.03, 0.01, 0.1]));
    let mesh = to_mesh(&tris);
    assert!(mesh.open_edges().is_none());
    let noise = Matrix6::from_diagonal(&Vector6::new(1e-4, 1e-4, 1e-4, 1e-7, 1e-7, 1e-7));
    // Pushed along -x at the outer face of the +x finger: the line also
    // enters the other finger's inner face.
    let c = straight_push(Point3::new(0.03, 0.0, 0.08), Vector3::new(-5.0, 0.0, 0.0), noise);
    let e = locate_on_mesh(&mesh, &c, &MeshConfig::default());
    assert_eq!(e.source, Source::Mesh);
    assert_eq!(e.inward_crossings, 2);
    assert_eq!(e.flags, vec![MeshFlag::AmbiguousOnMesh]);
    assert!((e.point().unwrap() - Point3::new(0.03, 0.0, 0.08)).norm() < 1e-9);
    // Pushed along -y at the palm's height, between the fingers: the line
    // meets no finger.
    let c = straight_push(Point3::new(0.0, 0.01, 0.08), Vector3::new(0.0, -5.0, 0.0), noise);
    let e = locate_on_mesh(&mesh, &c, &MeshConfig::default());
    assert_eq!(e.source, Source::Wrench);
    assert_eq!(e.flags, vec![MeshFlag::MissesMesh]);
    // A pull (the force leaving the surface) enters nowhere from outside
    // the side it acts on: the line along +x at the outer +x face enters
    // only the -x finger's outer face, far away, which is still reported.
    let c = straight_push(Point3::new(0.03, 0.0, 0.08), Vector3::new(5.0, 0.0, 0.0), noise);
    let e = locate_on_mesh(&mesh, &c, &MeshConfig::default());
    assert!(
        (e.point().unwrap() - Point3::new(-0.03, 0.0, 0.08)).norm() < 1e-9,
        "{e:?}"
    );
    assert_eq!(e.flags, vec![MeshFlag::AmbiguousOnMesh]);
}

/// An observable contact: the point `p` with covariance `c`, the force
/// along `force`.
fn observable(p: Point3<f64>, c: Matrix3<f64>, force: Vector3<f64>) -> ContactResult {
    let mut r = straight_push(p, force, Matrix6::identity() * 1e-6);
    r.estimate.fix = Some(PointFix {
        point: p,
        covariance: c,
    });
    r
}

#[test]
fn a_point_over_the_gap_between_fingers_is_off_the_surface_and_a_near_one_is_fused() {
    let mut tris = cuboid([-0.03, -0.01, 0.05], [-0.01, 0.01, 0.1]);
    tris.extend(cuboid([0.01, -0.01, 0.05], [0.03, 0.01, 0.1]));
    let mesh = to_mesh(&tris);
    let c = Matrix3::from_diagonal(&Vector3::new(1e-8, 1e-8, 1e-8));
    let down = Vector3::new(0.0, 0.0, -5.0);
    // At the fingers' top height but over the 20 mm gap, 0.1 mm sigma: the
    // plane z = 0.1 holds it, the surface does not.
    let e = locate_on_mesh(
        &mesh,
        &observable(Point3::new(0.0, 0.0, 0.1), c, down),
        &MeshConfig::default(),
    );
    assert_eq!(e.source, Source::Wrench, "{e:?}");
    assert_eq!(e.flags, vec![MeshFlag::OffSurface]);
    // 0.1 mm above a finger's top face: fused with it.
    let p = Point3::new(0.02, 0.003, 0.1001);
    let e = locate_on_mesh(&mesh, &observable(p, c, down), &MeshConfig::default());
    assert_eq!(e.source, Source::Fused, "{e:?}");
    let q = e.point().unwrap();
    // Equal sigmas of the point and of the surface: the offset halves.
    assert!((q.z - 0.10005).abs() < 1e-9 && (q.xy() - p.xy()).norm() < 1e-9, "{q:?}");
    assert!(e.covariance().unwrap()[(2, 2)] < 0.6 * c[(2, 2)]);
    let chi = e.surface_chi_square.unwrap();
    // d² / (σ² + σ_s²) = 1e-8 / (1e-8 + 1e-8)
    assert!((chi - 0.5).abs() < 1e-6, "{chi}");
}
