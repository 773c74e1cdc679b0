//! One contact on the tool's mesh: the single-wrench point where the line
//! of action enters the surface, and the geometry-free point constrained to
//! the surface (the maths: docs/estimators.md, "On the tool's mesh").
//!
//! * **Not observable geometry-free** (the force did not turn): the line
//!   meets the surface; of its crossings, those where the force pushes in
//!   (`u · n_out < 0`) are candidates (the line of the event's mean wrench,
//!   whose covariance is known: [`ftloc_core::MeanWrench`]); the first along the force is the
//!   point ([`Source::Mesh`]), [`MeshFlag::AmbiguousOnMesh`] when there are
//!   several, [`MeshFlag::MissesMesh`] when there is none. Its covariance
//!   is the line's, carried onto the local facet plane to first order
//!   ([`line_point_covariance`]).
//! * **Observable**: the geometry-free point `p̂` (covariance `C`) is
//!   constrained to the surface: the facet plane `nᵀq = c` that minimises
//!   the Mahalanobis distance `(q - p̂)ᵀ C⁻¹ (q - p̂)`, found by projecting
//!   onto the mesh and iterating ([`constrain_to_plane`]); the result is
//!   [`Source::Fused`] with the updated covariance. When the normal offset's
//!   chi-square `d² / (nᵀCn + σ_s²)` is above
//!   [`MeshConfig::off_surface_chi_square`] the point is not snapped:
//!   [`MeshFlag::OffSurface`], [`Source::Wrench`].

use ftloc_core::{ContactFlag, ContactResult, LineOfAction, MeanWrench, PointFix};
use nalgebra::{Matrix2, Matrix3, Matrix3x2, Matrix3x6, Point3, Vector3};

use crate::tool_mesh::{LineHit, ToolMesh};

/// Chi-square(1) at 0.999: a normal offset beyond it is not the surface.
pub const CHI2_1_999: f64 = 10.828;

/// Settings of [`locate_on_mesh`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshConfig {
    /// One-sigma error (m) of the mesh's surface along its normal (the CAD
    /// model's and the tessellation's tolerance, the tool's wear).
    pub surface_std_m: f64,
    /// Above this chi-square of the geometry-free point's normal offset the
    /// point is flagged `off_surface` and not snapped.
    pub off_surface_chi_square: f64,
    /// Two surface solutions whose chi-squares differ by less than this
    /// (and that are more than 3 sigma apart) are ambiguous.
    pub ambiguity_chi_square: f64,
}

impl Default for MeshConfig {
    fn default() -> Self {
        Self {
            surface_std_m: 1e-4,
            off_surface_chi_square: CHI2_1_999,
            ambiguity_chi_square: 4.0,
        }
    }
}

/// Which estimate a contact's point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The geometry-free estimate (or no point), the mesh not used.
    Wrench,
    /// The line of action's entry into the mesh (the force did not turn).
    Mesh,
    /// The geometry-free estimate constrained to the surface.
    Fused,
}

impl Source {
    /// The JSON name.
    pub fn as_str(self) -> &'static str {
        match self {
            Source::Wrench => "wrench",
            Source::Mesh => "mesh",
            Source::Fused => "fused",
        }
    }
}

/// What the mesh says about a contact that is worth a flag.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFlag {
    /// The geometry-free point is far from the surface in sigma terms (a
    /// wrong mesh or pose, a second contact): not snapped.
    OffSurface,
    /// Several surface points fit equally well (a concave tool).
    AmbiguousOnMesh,
    /// The line of action does not enter the mesh where the force pushes in.
    MissesMesh,
}

impl MeshFlag {
    /// The JSON name.
    pub fn as_str(self) -> &'static str {
        match self {
            MeshFlag::OffSurface => "off_surface",
            MeshFlag::AmbiguousOnMesh => "ambiguous_on_mesh",
            MeshFlag::MissesMesh => "misses_mesh",
        }
    }
}

/// A contact's estimate with the mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshEstimate {
    /// Which estimate `fix` is.
    pub source: Source,
    /// The point (m) and its covariance (m²) for [`Source::Mesh`] and
    /// [`Source::Fused`]; `None` for [`Source::Wrench`] (the geometry-free
    /// estimate stands).
    pub fix: Option<PointFix>,
    /// The flags.
    pub flags: Vec<MeshFlag>,
    /// Crossings of the line of action where the force pushes in.
    pub inward_crossings: usize,
    /// The surface's unit outward normal at the point, when there is one.
    pub normal: Option<Vector3<f64>>,
    /// For an observable contact: the chi-square (1 dof) of the
    /// geometry-free point's offset from the surface along its normal.
    pub surface_chi_square: Option<f64>,
}

impl MeshEstimate {
    /// The point (m), if the mesh fixed one.
    pub fn point(&self) -> Option<Point3<f64>> {
        self.fix.map(|f| f.point)
    }

    /// Its covariance (m²), with the point.
    pub fn covariance(&self) -> Option<Matrix3<f64>> {
        self.fix.map(|f| f.covariance)
    }

    fn wrench(flags: Vec<MeshFlag>, inward_crossings: usize) -> Self {
        Self {
            source: Source::Wrench,
            fix: None,
            flags,
            inward_crossings,
            normal: None,
            surface_chi_square: None,
        }
    }
}

/// The contact `result` on `mesh` (both in the sensor frame).
pub fn locate_on_mesh(mesh: &ToolMesh, result: &ContactResult, config: &MeshConfig) -> MeshEstimate {
    let line = &result.estimate.line;
    let hits = mesh.line_hits(&line.point, &line.direction);
    let inward: Vec<LineHit> = hits.into_iter().filter(|h| h.is_inward(&line.direction)).collect();
    match result.estimate.fix {
        Some(fix) => fuse(mesh, &fix.point, &fix.covariance, &line.direction, &inward, config),
        None => {
            let Some(mean) = result.mean_wrench.map(|m| scaled(m, result)) else {
                return MeshEstimate::wrench(Vec::new(), inward.len());
            };
            // The mean wrench's own line: the one its covariance describes
            // (the reported line weighs samples by |f|², a less efficient
            // estimate of the same line).
            let Ok(line) = LineOfAction::from_wrench(&mean.wrench) else {
                return MeshEstimate::wrench(vec![MeshFlag::MissesMesh], 0);
            };
            let inward: Vec<LineHit> = mesh
                .line_hits(&line.point, &line.direction)
                .into_iter()
                .filter(|h| h.is_inward(&line.direction))
                .collect();
            let mut flags = Vec::new();
            if inward.len() > 1 {
                flags.push(MeshFlag::AmbiguousOnMesh);
            }
            // The first crossing along the force with a defined covariance.
            let found = inward.iter().find_map(|h| {
                line_point_covariance(&mean, &h.point, &h.normal, &line.direction, config.surface_std_m).map(|c| (h, c))
            });
            match found {
                Some((hit, covariance)) => MeshEstimate {
                    source: Source::Mesh,
                    fix: Some(PointFix {
                        point: hit.point,
                        covariance,
                    }),
                    flags,
                    inward_crossings: inward.len(),
                    normal: Some(hit.normal),
                    surface_chi_square: None,
                },
                None => MeshEstimate::wrench(vec![MeshFlag::MissesMesh], inward.len()),
            }
        }
    }
}

/// The mean wrench's covariance scaled by the fit's reduced chi-square when
/// the contact is flagged `model_mismatch` (as the point's covariance is).
fn scaled(mut mean: MeanWrench, result: &ContactResult) -> MeanWrench {
    let red = result.estimate.diagnostics.reduced_chi_square();
    if result.flags.contains(ContactFlag::ModelMismatch) && red.is_finite() && red > 1.0 {
        mean.covariance *= red;
    }
    mean
}

/// Two unit vectors spanning the plane normal to unit `n`.
fn plane_basis(n: &Vector3<f64>) -> Matrix3x2<f64> {
    let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let t1 = n.cross(&helper).normalize();
    let t2 = n.cross(&t1);
    Matrix3x2::from_columns(&[t1, t2])
}

/// The covariance (m²) of the point `x` where the line of action of `mean`
/// (direction `u`) crosses the surface plane through `x` with unit normal
/// `n`, to first order: the line moves with the mean wrench, and the point
/// moves with it along the plane.
///
/// With `x = x₀ + T y` (`T` the plane's basis) the line condition
/// `x × f = m⊥` linearises to `A δy = [x]× δf - δm`, `A = [f]× T`; its
/// least-squares solution (exact up to the pitch along `f`, which `Aᵀ`
/// removes) is `δy = -(AᵀA)⁻¹ Aᵀ B δw`, `B = [-[x]×, I]`. So
/// `Σx = T J Σw Jᵀ Tᵀ` with `J = -(AᵀA)⁻¹ Aᵀ B`, plus the surface's own
/// error moved along the line, `σ_s² u uᵀ / (n·u)²`. `None` when the line
/// grazes the plane (`AᵀA` singular).
pub fn line_point_covariance(
    mean: &MeanWrench,
    x: &Point3<f64>,
    n: &Vector3<f64>,
    u: &Vector3<f64>,
    surface_std_m: f64,
) -> Option<Matrix3<f64>> {
    let t = plane_basis(n);
    let a = ftloc_core::wrench::skew(&mean.wrench.force) * t;
    let ata: Matrix2<f64> = a.transpose() * a;
    // Relative to |f|², a grazing line (n·u → 0) makes AᵀA singular.
    let f2 = mean.wrench.force.norm_squared();
    let det = ata.determinant();
    if det.is_nan() || det <= 1e-12 * f2 * f2 {
        return None;
    }
    let ata_inv = ata.try_inverse()?;
    let mut b = Matrix3x6::zeros();
    b.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(-ftloc_core::wrench::skew(&x.coords)));
    b.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
    let j = -(ata_inv * a.transpose() * b);
    let in_plane = t * (j * mean.covariance * j.transpose()) * t.transpose();
    let nu = n.dot(u);
    let along = u * u.transpose() * (surface_std_m * surface_std_m / (nu * nu));
    let c = in_plane + along;
    c.iter().all(|v| v.is_finite()).then_some(0.5 * (c + c.transpose()))
}

/// The point `p̂` (covariance `C`) constrained to the plane through `q0`
/// with unit normal `n`, the plane itself known to `σ_s` along `n`: the
/// minimum of the Mahalanobis distance, `q = p̂ - K d`, `d = nᵀ(p̂ - q0)`,
/// `K = C n / s`, `s = nᵀCn + σ_s²`, with covariance `C - K nᵀ C` and the
/// offset's chi-square `d² / s`.
pub fn constrain_to_plane(
    p: &Point3<f64>,
    c: &Matrix3<f64>,
    q0: &Point3<f64>,
    n: &Vector3<f64>,
    surface_std_m: f64,
) -> (Point3<f64>, Matrix3<f64>, f64) {
    let cn = c * n;
    let s = n.dot(&cn) + surface_std_m * surface_std_m;
    let d = n.dot(&(p - q0));
    let k = cn / s;
    let q = p - k * d;
    let cov = c - k * cn.transpose();
    (q, 0.5 * (cov + cov.transpose()), d * d / s)
}

/// One surface solution of the fusion.
#[derive(Debug, Clone, Copy)]
struct Solution {
    point: Point3<f64>,
    covariance: Matrix3<f64>,
    chi_square: f64,
    normal: Vector3<f64>,
}

/// The most likely surface point from a facet: constrain to its plane,
/// project the result onto the mesh, take that facet's plane, until the
/// point stays (at most 8 passes). When the plane's optimum is not on the
/// surface (over a gap, past an edge), the surface point nearest it, with
/// its full Mahalanobis distance as the chi-square.
fn solve_from(
    mesh: &ToolMesh,
    p: &Point3<f64>,
    c: &Matrix3<f64>,
    start: (Point3<f64>, u32),
    surface_std_m: f64,
) -> Solution {
    let (mut on_surface, mut triangle) = start;
    let mut best = None;
    for _ in 0..8 {
        let n = mesh.normal(triangle);
        let (q, cov, chi) = constrain_to_plane(p, c, &on_surface, &n, surface_std_m);
        let solution = Solution {
            point: q,
            covariance: cov,
            chi_square: chi,
            normal: n,
        };
        let (next, next_triangle) = mesh.project(&q);
        best = Some(solution);
        if (next - q).norm() <= 1e-9 || next_triangle == triangle {
            break;
        }
        on_surface = next;
        triangle = next_triangle;
    }
    let Some(mut best) = best else {
        return Solution {
            point: *p,
            covariance: *c,
            chi_square: f64::INFINITY,
            normal: Vector3::zeros(),
        };
    };
    // The plane's optimum off its facet (over a gap, past an edge): the
    // surface point nearest it stands in, its chi-square the Mahalanobis
    // distance of that point (under C plus the surface's own error).
    let (on_surface, _) = mesh.project(&best.point);
    if (on_surface - best.point).norm() > (3.0 * surface_std_m).max(1e-6) {
        let n = best.normal;
        let s = c + n * n.transpose() * (surface_std_m * surface_std_m);
        let d = on_surface - p;
        best.chi_square = s.try_inverse().map_or(f64::INFINITY, |si| d.dot(&(si * d)));
        best.point = on_surface;
    }
    best
}

fn fuse(
    mesh: &ToolMesh,
    p: &Point3<f64>,
    c: &Matrix3<f64>,
    direction: &Vector3<f64>,
    inward: &[LineHit],
    config: &MeshConfig,
) -> MeshEstimate {
    let mut starts = vec![mesh.project(p)];
    starts.extend(inward.iter().map(|h| (h.point, h.triangle)));
    let mut solutions: Vec<Solution> = Vec::new();
    for start in starts {
        let s = solve_from(mesh, p, c, start, config.surface_std_m);
        if s.chi_square.is_finite() && !solutions.iter().any(|o| (o.point - s.point).norm() < 1e-7) {
            solutions.push(s);
        }
    }
    // A contact pushes: prefer the solutions where the force points in.
    if solutions.iter().any(|s| s.normal.dot(direction) < 0.0) {
        solutions.retain(|s| s.normal.dot(direction) < 0.0);
    }
    solutions.sort_by(|a, b| a.chi_square.total_cmp(&b.chi_square));
    let Some(best) = solutions.first().copied() else {
        return MeshEstimate::wrench(vec![MeshFlag::MissesMesh], inward.len());
    };
    if best.chi_square > config.off_surface_chi_square {
        let mut e = MeshEstimate::wrench(vec![MeshFlag::OffSurface], inward.len());
        e.surface_chi_square = Some(best.chi_square);
        return e;
    }
    let mut flags = Vec::new();
    let c_inv = c.try_inverse();
    let apart = |a: &Solution| match c_inv {
        Some(ci) => {
            let d = a.point - best.point;
            d.dot(&(ci * d)) > 9.0
        }
        None => false,
    };
    if solutions[1..]
        .iter()
        .any(|s| s.chi_square - best.chi_square < config.ambiguity_chi_square && apart(s))
    {
        flags.push(MeshFlag::AmbiguousOnMesh);
    }
    MeshEstimate {
        source: Source::Fused,
        fix: Some(PointFix {
            point: best.point,
            covariance: best.covariance,
        }),
        flags,
        inward_crossings: inward.len(),
        normal: Some(best.normal),
        surface_chi_square: Some(best.chi_square),
    }
}
