//! One line-mesh query and the loading of a 100 000-triangle mesh (a UV
//! sphere of radius 50 mm written as binary STL): `cargo bench -p
//! ftloc-mesh --bench mesh_query`. Results: benches/RESULTS.md.

#[path = "../tests/support/mod.rs"]
mod support;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ftloc_core::ContactResult;
use ftloc_mesh::{MeshConfig, MeshUnit, ToolMesh, load_mesh, locate_on_mesh};
use nalgebra::{Isometry3, Matrix6, Point3, Vector3};

const RADIUS_M: f64 = 0.05;

/// A UV sphere with `rings × segments × 2` triangles (minus the poles' degenerate halves).
fn sphere(rings: u32, segments: u32) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    let mut vertices = Vec::new();
    for i in 0..=rings {
        let polar = std::f64::consts::PI * f64::from(i) / f64::from(rings);
        for j in 0..segments {
            let azimuth = std::f64::consts::TAU * f64::from(j) / f64::from(segments);
            vertices.push(Point3::new(
                RADIUS_M * polar.sin() * azimuth.cos(),
                RADIUS_M * polar.sin() * azimuth.sin(),
                0.1 + RADIUS_M * polar.cos(),
            ));
        }
    }
    let mut triangles = Vec::new();
    for i in 0..rings {
        for j in 0..segments {
            let a = i * segments + j;
            let b = i * segments + (j + 1) % segments;
            let c = a + segments;
            let d = b + segments;
            if i > 0 {
                triangles.push([a, c, b]);
            }
            if i + 1 < rings {
                triangles.push([b, c, d]);
            }
        }
    }
    (vertices, triangles)
}

fn write_stl(path: &std::path::Path, vertices: &[Point3<f64>], triangles: &[[u32; 3]]) {
    let v = |p: &Point3<f64>| stl_io::Vector::new([p.x as f32, p.y as f32, p.z as f32]);
    let mesh: Vec<stl_io::Triangle> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let n = (b - a).cross(&(c - a)).normalize();
            stl_io::Triangle {
                normal: stl_io::Vector::new([n.x as f32, n.y as f32, n.z as f32]),
                vertices: [v(&a), v(&b), v(&c)],
            }
        })
        .collect();
    let mut file = std::fs::File::create(path).unwrap();
    stl_io::write_stl(&mut file, mesh.iter()).unwrap();
}

/// An unobservable contact whose line hits the sphere off-centre.
fn straight_push() -> ContactResult {
    support::straight_push(
        Point3::new(0.012, -0.021, 0.1),
        Vector3::new(-3.0, 1.0, -8.0),
        Matrix6::from_diagonal(&nalgebra::Vector6::new(1e-5, 1e-5, 1e-5, 1e-8, 1e-8, 1e-8)),
    )
}

fn benches(c: &mut Criterion) {
    let (vertices, triangles) = sphere(225, 224);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sphere.stl");
    write_stl(&path, &vertices, &triangles);
    let mesh: ToolMesh = load_mesh(&path, MeshUnit::Metre, &Isometry3::identity()).unwrap().mesh;
    eprintln!("mesh: {} triangles", mesh.triangle_count());
    let contact = straight_push();
    let line = contact.estimate.line;
    let config = MeshConfig::default();
    c.bench_function("line_hits_100k", |b| {
        b.iter(|| mesh.line_hits(black_box(&line.point), black_box(&line.direction)))
    });
    c.bench_function("locate_on_mesh_100k", |b| {
        b.iter(|| locate_on_mesh(black_box(&mesh), black_box(&contact), &config))
    });
    let mut group = c.benchmark_group("load");
    group.sample_size(10);
    group.bench_function("load_stl_100k", |b| {
        b.iter(|| load_mesh(black_box(&path), MeshUnit::Metre, &Isometry3::identity()).unwrap())
    });
    group.finish();
}

criterion_group!(mesh_query, benches);
criterion_main!(mesh_query);
