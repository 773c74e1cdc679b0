//! What the mesh crate's tests and its bench share: a contact result of a
//! straight push, as the pipeline reports it (not observable from the
//! wrench, its mean wrench and that wrench's covariance given).
#![allow(dead_code)]

use ftloc_core::contact::ContactFlags;
use ftloc_core::estimate::{Diagnostics, Estimate};
use ftloc_core::events::BaselineModel;
use ftloc_core::{ContactResult, LineOfAction, MeanWrench, Wrench};
use nalgebra::{Matrix6, Point3, Vector3};

/// A straight push of `force` at `point` with the mean wrench's covariance
/// `noise`, as the pipeline reports one: no point, the line.
pub fn straight_push(point: Point3<f64>, force: Vector3<f64>, noise: Matrix6<f64>) -> ContactResult {
    let wrench = Wrench::from_point_force(&point, &force);
    let line = LineOfAction::from_wrench(&wrench).unwrap();
    ContactResult {
        t_start: 0.0,
        t_end: 1.0,
        estimate: Estimate {
            fix: None,
            line,
            diagnostics: Diagnostics {
                samples: 1000,
                spread_deg: 0.0,
                min_information: 0.0,
                weakest_std_m: f64::INFINITY,
                weakest_direction: line.direction,
                residual_rms_n_m: 0.0,
                chi_square: 0.0,
                dof: 2997.0,
                mean_pitch_m: 0.0,
            },
        },
        peak_force_n: force.norm(),
        flags: ContactFlags::empty(),
        baseline: BaselineModel::default(),
        event_samples: 1000,
        spikes: 0,
        outlier_fraction: None,
        pitch_std_m: 0.0,
        mean_wrench: Some(MeanWrench {
            wrench,
            covariance: noise,
        }),
    }
}
