//! `ftloc locate --tool-mesh` through the real binary: the simulator's
//! straight and turning pushes on a box tool, located with meshes written
//! here (ASCII STL in millimetres in a frame of its own, OBJ) independently
//! of the simulator's `tool.stl`; a mesh in the wrong place; bad meshes and
//! flags (exit 2, one line naming the file or flag).

use crate::scenario_support;

use std::path::Path;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use scenario_support::{FAMILY_ALPHA, chi2_upper_quantile, ftloc, m3, run_json, simulate, v3};
use serde_json::Value;

/// The simulator's box (`mesh-straight`, `mesh-turning`): half extents and
/// centre height (m).
const HALF_M: [f64; 3] = [0.04, 0.03, 0.05];
const CENTRE_Z_M: f64 = 0.08;

/// The box's 12 triangles (outward winding) with `mesh_from_sensor`
/// applied, in metres.
fn box_triangles(mesh_from_sensor: &Isometry3<f64>) -> Vec<[Point3<f64>; 3]> {
    let corner = |sx: f64, sy: f64, sz: f64| {
        mesh_from_sensor * Point3::new(sx * HALF_M[0], sy * HALF_M[1], CENTRE_Z_M + sz * HALF_M[2])
    };
    let mut out = Vec::new();
    // Each face: its normal axis and sign; the quad's corners counter-clockwise seen from outside.
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut quad = Vec::new();
            for (ua, ub) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut s = [0.0; 3];
                s[axis] = sign;
                s[a] = ua * sign;
                s[b] = ub;
                quad.push(corner(s[0], s[1], s[2]));
            }
            out.push([quad[0], quad[1], quad[2]]);
            out.push([quad[0], quad[2], quad[3]]);
        }
    }
    out
}

/// An ASCII STL of `triangles`, coordinates × `scale`.
fn ascii_stl(triangles: &[[Point3<f64>; 3]], scale: f64) -> String {
    let mut s = String::from("solid box\n");
    for t in triangles {
        let n = (t[1] - t[0]).cross(&(t[2] - t[0])).normalize();
        s.push_str(&format!("  facet normal {} {} {}\n    outer loop\n", n.x, n.y, n.z));
        for p in t {
            s.push_str(&format!(
                "      vertex {} {} {}\n",
                p.x * scale,
                p.y * scale,
                p.z * scale
            ));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid box\n");
    s
}

/// An OBJ of `triangles` (shared vertices), metres.
fn obj(triangles: &[[Point3<f64>; 3]]) -> String {
    let mut vertices: Vec<Point3<f64>> = Vec::new();
    let mut faces = Vec::new();
    for t in triangles {
        let mut face = [0; 3];
        for (k, p) in t.iter().enumerate() {
            let i = vertices.iter().position(|v| (v - p).norm() < 1e-12).unwrap_or_else(|| {
                vertices.push(*p);
                vertices.len() - 1
            });
            face[k] = i + 1;
        }
        faces.push(face);
    }
    let mut s = String::from("# box\no box\n");
    for v in &vertices {
        s.push_str(&format!("v {} {} {}\n", v.x, v.y, v.z));
    }
    for f in &faces {
        s.push_str(&format!("f {} {} {}\n", f[0], f[1], f[2]));
    }
    s
}

fn contacts(json: &Value) -> &Vec<Value> {
    json["contacts"].as_array().unwrap()
}

/// Each contact against its truth event (same order: the events do not
/// overlap): the NEES in the plane of the surface, `χ²(2)`, under a
/// family-wise bound.
fn check_against_truth(json: &Value, truth: &Value, source: &str) {
    let events = truth["events"].as_array().unwrap();
    let list = contacts(json);
    assert_eq!(list.len(), events.len(), "{json}");
    let bound = chi2_upper_quantile(2, FAMILY_ALPHA / list.len() as f64);
    for (c, e) in list.iter().zip(events) {
        assert_eq!(c["source"], source, "{c}");
        assert_eq!(c["observable"], true, "{c}");
        assert!(c["flags"].as_array().is_none_or(|f| f.is_empty()), "{c}");
        let err = v3(&c["point"]) - v3(&e["point_in_sensor"]);
        let n = v3(&c["mesh"]["normal"]);
        let t1 = n
            .cross(&if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() })
            .normalize();
        let t2 = n.cross(&t1);
        let cov = m3(&c["covariance"]);
        let basis = nalgebra::Matrix3x2::from_columns(&[t1, t2]);
        let e2 = basis.transpose() * err;
        let c2 = basis.transpose() * cov * basis;
        let nees = e2.dot(&(c2.try_inverse().unwrap() * e2));
        assert!(nees < bound, "NEES {nees} (bound {bound}): {c}");
        // On the surface for a mesh point; for a fused one, within its
        // (small) normal sigma: the surface is known to 0.1 mm only.
        let normal_bound = if source == "mesh" {
            1e-6
        } else {
            4.0 * n.dot(&(cov * n)).sqrt()
        };
        assert!(err.dot(&n).abs() < normal_bound, "{c}");
    }
}

#[test]
fn straight_pushes_get_points_from_an_independent_ascii_stl_in_mm_with_a_pose() {
    let dir = tempfile::tempdir().unwrap();
    let (out, truth) = simulate(dir.path(), "mesh-straight", 3);
    // The mesh in a frame of its own: sensor_from_mesh = a turn of 30° about
    // z and a shift of 80 mm along it.
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 30f64.to_radians());
    let sensor_from_mesh = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.08), rotation);
    let stl = dir.path().join("box_mm.stl");
    std::fs::write(&stl, ascii_stl(&box_triangles(&sensor_from_mesh.inverse()), 1e3)).unwrap();
    let q = rotation.quaternion();
    let pose = format!("0,0,0.08,{},{},{},{}", q.w, q.i, q.j, q.k);
    let log = out.join("wrench.csv");
    let plain = run_json(&["locate"], &log);
    assert!(
        contacts(&plain)
            .iter()
            .all(|c| c["observable"] == false && c.get("source").is_none())
    );
    let stl_arg = stl.to_str().unwrap();
    let json = run_json(
        &[
            "locate",
            "--tool-mesh",
            stl_arg,
            "--mesh-unit",
            "mm",
            "--mesh-pose",
            &pose,
        ],
        &log,
    );
    check_against_truth(&json, &truth, "mesh");
    // The line is the same as without the mesh: only the point is added.
    for (a, b) in contacts(&json).iter().zip(contacts(&plain)) {
        assert_eq!(a["line"], b["line"]);
    }
    // The simulator's binary tool.stl gives the same points.
    let binary = out.join("tool.stl");
    let other = run_json(&["locate", "--tool-mesh", binary.to_str().unwrap()], &log);
    for (a, b) in contacts(&json).iter().zip(contacts(&other)) {
        assert!((v3(&a["point"]) - v3(&b["point"])).norm() < 1e-6, "{a} {b}");
    }
}

#[test]
fn turning_pushes_are_fused_with_an_obj_and_a_misplaced_mesh_is_flagged_not_snapped() {
    let dir = tempfile::tempdir().unwrap();
    let (out, truth) = simulate(dir.path(), "mesh-turning", 2);
    let mesh = dir.path().join("box.obj");
    std::fs::write(&mesh, obj(&box_triangles(&Isometry3::identity()))).unwrap();
    let log = out.join("wrench.csv");
    let json = run_json(&["locate", "--tool-mesh", mesh.to_str().unwrap()], &log);
    check_against_truth(&json, &truth, "fused");
    let plain = run_json(&["locate"], &log);
    for (a, b) in contacts(&json).iter().zip(contacts(&plain)) {
        assert_eq!(a["mesh"]["wrench_point"], b["point"]);
        // The surface adds information: the covariance shrinks.
        assert!(m3(&a["covariance"]).trace() < m3(&b["covariance"]).trace(), "{a}");
    }
    // The mesh 5 mm off along x: the points on the ±x faces are far off its
    // surface (tens of sigma) and keep their own values; the others slide
    // along their faces and still fuse.
    let shifted = run_json(
        &[
            "locate",
            "--tool-mesh",
            mesh.to_str().unwrap(),
            "--mesh-pose",
            "0.005,0,0,1,0,0,0",
        ],
        &log,
    );
    for ((c, p), e) in contacts(&shifted)
        .iter()
        .zip(contacts(&plain))
        .zip(truth["events"].as_array().unwrap())
    {
        let label = e["contacts"][0]["label"].as_str().unwrap_or("");
        let on_x = v3(&e["point_in_sensor"]).x.abs() > 0.039;
        if on_x {
            assert_eq!(c["source"], "wrench", "{label}: {c}");
            assert!(c["flags"].as_array().unwrap().iter().any(|f| f == "off_surface"), "{c}");
            assert_eq!(c["point"], p["point"]);
        } else {
            assert_eq!(c["source"], "fused", "{label}: {c}");
        }
    }
}

/// `ftloc locate LOG ARGS`: exit code and stderr.
fn fails(log: &Path, args: &[&str]) -> (i32, String) {
    let out = ftloc().arg("locate").arg(log).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_meshes_and_flags_exit_2_with_one_line_and_doubtful_ones_warn() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = simulate(dir.path(), "mesh-straight", 1);
    let log = out.join("wrench.csv");
    let d = dir.path();
    std::fs::write(d.join("empty.stl"), "solid empty\nendsolid empty\n").unwrap();
    std::fs::write(
        d.join("garbage.stl"),
        "solid x\n facet normal 0 0 1\n outer loop\n vertex 1 2\n",
    )
    .unwrap();
    std::fs::write(d.join("bad.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    std::fs::write(d.join("box.ply"), "ply\n").unwrap();
    let path = |name: &str| d.join(name).to_str().unwrap().to_owned();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--tool-mesh".into(), path("missing.stl")],
            "missing.stl: cannot read the mesh",
        ),
        (
            vec!["--tool-mesh".into(), path("empty.stl")],
            "empty.stl: the mesh has no triangles",
        ),
        (
            vec!["--tool-mesh".into(), path("garbage.stl")],
            "garbage.stl: line 4: not a valid STL file",
        ),
        (
            vec!["--tool-mesh".into(), path("bad.obj")],
            "bad.obj: line 3: not a valid OBJ file",
        ),
        (
            vec!["--tool-mesh".into(), path("box.ply")],
            "box.ply: unknown mesh format",
        ),
        (
            vec![
                "--tool-mesh".into(),
                out.join("tool.stl").to_str().unwrap().into(),
                "--mesh-unit".into(),
                "inch".into(),
            ],
            "--mesh-unit \"inch\" is unknown",
        ),
        (
            vec![
                "--tool-mesh".into(),
                out.join("tool.stl").to_str().unwrap().into(),
                "--mesh-pose".into(),
                "0,0,0,0,0,0,0".into(),
            ],
            "--mesh-pose \"0,0,0,0,0,0,0\" is not X,Y,Z,QW,QX,QY,QZ",
        ),
        (vec!["--mesh-unit".into(), "mm".into()], "--tool-mesh"),
    ];
    for (args, expected) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, stderr) = fails(&log, &args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    // A mesh in mm read as metres: a warning naming the fix, and no point
    // (the lines miss it).
    let mm = d.join("box_mm.stl");
    std::fs::write(&mm, ascii_stl(&box_triangles(&Isometry3::identity()), 1e3)).unwrap();
    let json = run_json(&["locate", "--tool-mesh", mm.to_str().unwrap()], &log);
    let warnings = json["warnings"].to_string();
    assert!(
        warnings.contains("box_mm.stl: the mesh is") && warnings.contains("--mesh-unit mm"),
        "{warnings}"
    );
    // The mesh's warnings come first, as data too.
    assert_eq!(json["warning_details"][0]["kind"], "mesh_size", "{json}");
    assert_eq!(json["warning_details"][0]["message"], json["warnings"][0], "{json}");
    // A box with one triangle missing: not closed.
    let mut open = box_triangles(&Isometry3::identity());
    open.pop();
    let open_path = d.join("open.stl");
    std::fs::write(&open_path, ascii_stl(&open, 1.0)).unwrap();
    let json = run_json(&["locate", "--tool-mesh", open_path.to_str().unwrap()], &log);
    assert!(
        json["warnings"]
            .to_string()
            .contains("open.stl: the mesh is not closed"),
        "{json}"
    );
}

#[test]
fn on_two_fingers_straight_pushes_along_x_are_ambiguous_and_turning_ones_are_resolved() {
    let dir = tempfile::tempdir().unwrap();
    let (out, truth) = simulate(dir.path(), "mesh-fingers-straight", 4);
    let mesh = out.join("tool.stl");
    let json = run_json(
        &["locate", "--tool-mesh", mesh.to_str().unwrap()],
        &out.join("wrench.csv"),
    );
    let events = truth["events"].as_array().unwrap();
    assert_eq!(contacts(&json).len(), events.len());
    for (c, e) in contacts(&json).iter().zip(events) {
        let label = e["contacts"][0]["label"].as_str().unwrap();
        let flags = c["flags"]
            .as_array()
            .map_or(vec![], |f| f.iter().map(|x| x.to_string()).collect());
        let error_m = (v3(&c["point"]) - v3(&e["point_in_sensor"])).norm();
        assert_eq!(c["source"], "mesh", "{label}: {c}");
        if label.contains("front") {
            // Only one finger on its line.
            assert!(flags.is_empty() && c["mesh"]["inward_crossings"] == 1, "{label}: {c}");
            assert!(error_m < 1e-3, "{label}: {error_m}");
        } else {
            // The line along x enters both fingers: flagged; the first
            // entry along the force is right for an outer face, the other
            // finger's outer face for an inner one.
            assert!(flags.contains(&"\"ambiguous_on_mesh\"".to_owned()), "{label}: {c}");
            assert_eq!(c["mesh"]["inward_crossings"], 2, "{label}: {c}");
            let expected = if label.contains("outer") { 0.0 } else { 0.05 };
            assert!((error_m - expected).abs() < 1e-3, "{label}: error {error_m} m");
        }
    }
    // With a turning force the wrench's own point picks the face: no flag,
    // every point on its finger.
    let (out, truth) = simulate(dir.path(), "mesh-fingers-turning", 4);
    let json = run_json(
        &["locate", "--tool-mesh", mesh.to_str().unwrap()],
        &out.join("wrench.csv"),
    );
    check_against_truth(&json, &truth, "fused");
}
