//! The known-geometry baselines against hand-worked cases, including tangent
//! and missing intersections.

use crate::common;

use approx::assert_relative_eq;
use common::refused;
use ftloc_core::surface::{Cylinder, Plane, Probe, Sphere, Surface, estimate_on_surface};
use ftloc_core::{CoreError, Wrench};
use nalgebra::{Point3, Vector3};

/// The wrench of force `f` applied at `p`.
fn at(p: [f64; 3], f: [f64; 3]) -> Wrench {
    Wrench::from_point_force(&Point3::from(p), &Vector3::from(f))
}

#[test]
fn plane_keeps_the_pushing_root_only() {
    let plane = Plane::new(Point3::new(0.0, 0.0, 0.2), Vector3::new(0.0, 0.0, 2.0)).unwrap();
    // Force down onto the top face z = 0.2 at (0.01, 0.02, 0.2), slanted.
    let hit = plane
        .intersect(&at([0.01, 0.02, 0.2], [1.0, 0.5, -4.0]))
        .unwrap()
        .unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.01, 0.02, 0.2), epsilon = 1e-12);
    assert_relative_eq!(hit.normal, Vector3::z(), epsilon = 1e-15);
    // Pulling away from the surface: no contact.
    assert!(
        plane
            .intersect(&at([0.01, 0.02, 0.2], [0.0, 0.0, 4.0]))
            .unwrap()
            .is_none()
    );
    // Force parallel to the plane (in it, or beside it): tangent, no contact.
    assert!(
        plane
            .intersect(&at([0.01, 0.02, 0.2], [1.0, 0.0, 0.0]))
            .unwrap()
            .is_none()
    );
    assert!(
        plane
            .intersect(&at([0.0, 0.0, 0.5], [0.0, 1.0, 0.0]))
            .unwrap()
            .is_none()
    );
}

#[test]
fn sphere_entry_root_tangent_and_miss() {
    let sphere = Sphere::new(Point3::new(0.0, 0.0, 0.1), 0.05).unwrap();
    // Pushing along -x through the centre: enters at x = +0.05.
    let hit = sphere
        .intersect(&at([0.3, 0.0, 0.1], [-2.0, 0.0, 0.0]))
        .unwrap()
        .unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.05, 0.0, 0.1), epsilon = 1e-12);
    assert_relative_eq!(hit.normal, Vector3::x(), epsilon = 1e-12);
    // The same line with the force reversed enters on the other side.
    let hit = sphere
        .intersect(&at([0.3, 0.0, 0.1], [2.0, 0.0, 0.0]))
        .unwrap()
        .unwrap();
    assert_relative_eq!(hit.point, Point3::new(-0.05, 0.0, 0.1), epsilon = 1e-12);
    // A line at distance 0.03 from the centre: chord half-length 0.04.
    let hit = sphere
        .intersect(&at([0.0, 0.03, 0.1], [-1.0, 0.0, 0.0]))
        .unwrap()
        .unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.04, 0.03, 0.1), epsilon = 1e-12);
    assert_relative_eq!(hit.normal, Vector3::new(0.8, 0.6, 0.0), epsilon = 1e-12);
    // Tangent (distance exactly r; binary-exact numbers) and miss.
    let sphere = Sphere::new(Point3::origin(), 0.5).unwrap();
    assert!(
        sphere
            .intersect(&at([0.0, 0.5, 0.0], [-1.0, 0.0, 0.0]))
            .unwrap()
            .is_none()
    );
    assert!(
        sphere
            .intersect(&at([0.0, 0.5 + 1e-9, 0.0], [-1.0, 0.0, 0.0]))
            .unwrap()
            .is_none()
    );
}

#[test]
fn cylinder_side_caps_rim_tangent_and_miss() {
    // Axis z, base at z = 0, length 0.2, radius 0.05.
    let cyl = Cylinder::new(Point3::origin(), Vector3::new(0.0, 0.0, 3.0), 0.2, 0.05).unwrap();
    // Side: push along -x at height 0.1, offset y = 0.03 -> enters at x = 0.04.
    let hit = cyl.intersect(&at([0.5, 0.03, 0.1], [-1.0, 0.0, 0.0])).unwrap().unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.04, 0.03, 0.1), epsilon = 1e-12);
    assert_relative_eq!(hit.normal, Vector3::new(0.8, 0.6, 0.0), epsilon = 1e-12);
    // Top cap: push down at (0.01, 0.02).
    let hit = cyl
        .intersect(&at([0.01, 0.02, 0.5], [0.0, 0.0, -3.0]))
        .unwrap()
        .unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.01, 0.02, 0.2), epsilon = 1e-12);
    assert_relative_eq!(hit.normal, Vector3::z(), epsilon = 1e-15);
    // Bottom cap: push up.
    let hit = cyl
        .intersect(&at([0.01, 0.02, -0.5], [0.0, 0.0, 3.0]))
        .unwrap()
        .unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.01, 0.02, 0.0), epsilon = 1e-12);
    assert_relative_eq!(hit.normal, -Vector3::z(), epsilon = 1e-15);
    // Slanted through the top cap: from (0, 0, 0.3) along (0.1, 0, -1) meets z = 0.2 at x = 0.01.
    let hit = cyl.intersect(&at([0.0, 0.0, 0.3], [0.1, 0.0, -1.0])).unwrap().unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.01, 0.0, 0.2), epsilon = 1e-12);
    // Slanted so that it enters through the side: from (0.25, 0, 0.15) along (-1, 0, -0.1).
    // Side x = 0.05 at s = 0.2 (per unit x): z = 0.15 - 0.02 = 0.13, inside the caps.
    let hit = cyl
        .intersect(&at([0.25, 0.0, 0.15], [-1.0, 0.0, -0.1]))
        .unwrap()
        .unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.05, 0.0, 0.13), epsilon = 1e-12);
    assert_relative_eq!(hit.normal, Vector3::x(), epsilon = 1e-12);
    // Parallel to the axis, on the rim (distance = r): meets the closed cap at the rim.
    let hit = cyl.intersect(&at([0.05, 0.0, 0.5], [0.0, 0.0, -1.0])).unwrap().unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.05, 0.0, 0.2), epsilon = 1e-12);
    // Parallel to the axis outside the radius: miss.
    assert!(
        cyl.intersect(&at([0.06, 0.0, 0.5], [0.0, 0.0, -1.0]))
            .unwrap()
            .is_none()
    );
    // Tangent to the side (grazing): no contact.
    assert!(
        cyl.intersect(&at([0.3, 0.05, 0.1], [-1.0, 0.0, 0.0]))
            .unwrap()
            .is_none()
    );
    // Above the top cap, horizontal: miss.
    assert!(
        cyl.intersect(&at([0.3, 0.0, 0.25], [-1.0, 0.0, 0.0]))
            .unwrap()
            .is_none()
    );
    // Passes the infinite cylinder but beyond the caps (slanted): miss.
    assert!(cyl.intersect(&at([0.0, 0.0, 0.6], [1.0, 0.0, -1.0])).unwrap().is_none());
}

#[test]
fn probe_contact_on_the_tip_plane() {
    let probe = Probe::new(Vector3::new(0.0, 0.0, 1.0), 0.15).unwrap();
    assert_relative_eq!(probe.tip().unwrap(), Point3::new(0.0, 0.0, 0.15), epsilon = 1e-15);
    // Axial push at the tip.
    let hit = probe
        .intersect(&at([0.0, 0.0, 0.15], [0.0, 0.0, -5.0]))
        .unwrap()
        .unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.0, 0.0, 0.15), epsilon = 1e-12);
    // Slanted push at a point 2 mm off the tip, on the tip plane.
    let hit = probe
        .intersect(&at([0.002, 0.0, 0.15], [1.0, 1.0, -5.0]))
        .unwrap()
        .unwrap();
    assert_relative_eq!(hit.point, Point3::new(0.002, 0.0, 0.15), epsilon = 1e-12);
    // Pulling the probe, or a purely lateral force: no contact.
    assert!(
        probe
            .intersect(&at([0.0, 0.0, 0.15], [0.0, 0.0, 5.0]))
            .unwrap()
            .is_none()
    );
    assert!(
        probe
            .intersect(&at([0.0, 0.0, 0.15], [5.0, 0.0, 0.0]))
            .unwrap()
            .is_none()
    );
}

#[test]
fn invalid_shapes_and_inputs_are_errors() {
    assert_eq!(refused(Sphere::new(Point3::origin(), 0.0)), "sphere radius_m");
    assert_eq!(refused(Sphere::new(Point3::origin(), f64::NAN)), "sphere radius_m");
    assert_eq!(refused(Plane::new(Point3::origin(), Vector3::zeros())), "plane normal");
    assert_eq!(
        refused(Cylinder::new(Point3::origin(), Vector3::z(), -1.0, 0.1)),
        "cylinder length_m"
    );
    assert_eq!(
        refused(Cylinder::new(Point3::origin(), Vector3::z(), 1.0, 0.0)),
        "cylinder radius_m"
    );
    assert_eq!(
        refused(Cylinder::new(Point3::origin(), Vector3::zeros(), 1.0, 0.1)),
        "cylinder axis"
    );
    assert_eq!(refused(Probe::new(Vector3::z(), -0.1)), "probe length_m");
    assert!(matches!(
        Probe::new(Vector3::new(f64::INFINITY, 0.0, 0.0), 0.1),
        Err(CoreError::NonFinite { what: "probe axis" })
    ));
    // A shape built with public fields and bad values is caught when used.
    let bad = Sphere {
        center: Point3::origin(),
        radius_m: -1.0,
    };
    assert_eq!(
        refused(bad.intersect(&at([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]))),
        "sphere radius_m"
    );
    let sphere = Sphere::new(Point3::origin(), 0.1).unwrap();
    let nan = Wrench::new(Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros());
    assert!(matches!(sphere.intersect(&nan), Err(CoreError::NonFinite { .. })));
    assert!(matches!(
        sphere.intersect(&Wrench::default()),
        Err(CoreError::ZeroForce { .. })
    ));
    assert!(estimate_on_surface(&[nan], &sphere).is_err());
}

#[test]
fn estimate_on_surface_weights_by_force_squared() {
    let plane = Plane::new(Point3::new(0.0, 0.0, 0.2), Vector3::z()).unwrap();
    let ws = [
        at([0.01, 0.0, 0.2], [0.0, 0.0, -1.0]),
        at([0.04, 0.0, 0.2], [0.0, 0.0, -2.0]),
        Wrench::default(),                    // zero force: skipped
        at([0.5, 0.0, 0.2], [0.0, 0.0, 3.0]), // pulling: skipped
    ];
    let p = estimate_on_surface(&ws, &plane).unwrap().unwrap();
    // (1 * 0.01 + 4 * 0.04) / 5 = 0.034
    assert_relative_eq!(p, Point3::new(0.034, 0.0, 0.2), epsilon = 1e-12);
    assert!(estimate_on_surface(&ws[2..], &plane).unwrap().is_none());
    assert!(estimate_on_surface(&[], &plane).unwrap().is_none());
}
