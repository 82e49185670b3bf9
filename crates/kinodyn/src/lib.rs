#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod batch;
pub mod bench;
pub mod data;
pub mod dynamics;
pub mod error;
pub mod geometry;
pub mod io;
pub mod kinematics;
pub mod library;
pub mod math;
pub mod model;
pub mod simulation;
pub mod spatial;
pub mod study;
pub mod symbolic;
pub mod trajectory;
pub mod units;
pub mod visuals;

pub use data::Data;
pub use error::{Error, Result};
pub use kinematics::ReferenceFrame;
pub use model::{
    DhConvention, DhTable, Drive, Frame, Joint, JointKind, Limits, Link, Model, ModelParts,
};
pub use spatial::{AngleAxis, Inertial, Quaternion, Rpy, Se3};

/// The names most programs need: `use kinodyn::prelude::*;`.
pub mod prelude {
    pub use crate::kinematics::{fk, task_jacobian, tool_jacobian};
    pub use crate::math::{DMat, DVec, Mat3, Vec3};
    pub use crate::{Data, Error, Model, ReferenceFrame, Result, Se3};
}
