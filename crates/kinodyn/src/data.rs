//! `Data`: every per-state result and scratch buffer of the algorithms,
//! allocated once by [`Data::new`] for one model.

use crate::math::{DMat, DVec, Vec3};
use crate::model::Model;
use crate::spatial::Se3;

/// Per-state results of the algorithms, sized for one [`Model`]. Algorithms
/// are free functions that write into the fields named in their docs.
#[derive(Clone, Debug)]
pub struct Data {
    /// Body frame of each joint (joint frame after its motion) in the world, from `fk`.
    pub t_world_body: Vec<Se3>,
    /// Link frame of each link in the world (D-H frame {i} for D-H models), from `fk`.
    pub t_world_link: Vec<Se3>,
    /// Tool frame in the world, from `fk`.
    pub t_world_tool: Se3,
    /// Each joint's axis in world coordinates, from `fk`.
    pub axis_world: Vec<Vec3>,
    /// Geometric Jacobian, 6 x n, rows `vx vy vz wx wy wz`, from the Jacobian functions.
    pub jacobian: DMat,
    /// Task coordinates, from `task_coordinates`.
    pub task: DVec,
    /// Task Jacobian, (task dim) x n, from `task_jacobian`.
    pub task_jacobian: DMat,
}

impl Data {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        let m = model.task_space().map_or(0, |t| t.len());
        Data {
            t_world_body: vec![Se3::identity(); n],
            t_world_link: vec![Se3::identity(); n],
            t_world_tool: Se3::identity(),
            axis_world: vec![Vec3::zeros(); n],
            jacobian: DMat::zeros(6, n),
            task: DVec::zeros(m),
            task_jacobian: DMat::zeros(m, n),
        }
    }
}
