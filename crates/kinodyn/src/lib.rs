#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod batch;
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

/// Loads a robot by a built-in's name, a TOML model file or a URDF:
/// [`library::load_robot`].
pub use library::load_robot as load;

/// The names a program calls first: `use kinodyn::prelude::*;`.
///
/// Loading ([`load`]: a built-in's name, a `.toml` model file or
/// a `.urdf`), the [`Model`] and its [`Data`], forward kinematics and the
/// Jacobians, the dynamics (RNEA, CRBA, ABA, forward and inverse dynamics,
/// gravity), simulation and the case study, with the error and math types.
///
/// ```
/// use kinodyn::prelude::*;
///
/// let model = load("scara")?;
/// let mut data = Data::new(&model);
/// let q = [0.8, 0.0, std::f64::consts::FRAC_PI_2, 0.1];
/// let pose = *fk(&model, &mut data, &q);
/// let j = tool_jacobian(&model, &mut data, &q, ReferenceFrame::World).clone();
/// let m = crba(&model, &mut data, &q).clone();
/// let tau = rnea(&model, &mut data, &q, &[0.0; 4], &[1.0, 0.0, 0.0, 0.0]).clone();
/// let qdd = aba(&model, &mut data, &q, &[0.0; 4], tau.as_slice());
/// assert!((qdd[0] - 1.0).abs() < 1e-9);
/// assert_eq!((j.nrows(), m.nrows()), (6, 4));
/// assert!((pose.translation - Vec3::new(0.4, -0.1577, 1.05)).norm() < 1e-12);
///
/// // drive the robot along a planned motion by its feed-forward torques
/// use kinodyn::trajectory::{PolynomialProfile, PolynomialTrajectory};
/// let q_end = [0.5, 0.3, 1.0, 0.05];
/// let plan = PolynomialTrajectory::new(PolynomialProfile::Septic4567, &q, &q_end, 1.0)?;
/// let mut controller = simulation::FeedForward::new(&plan);
/// let options = SimOptions::new(Integrator::Rk4 { dt: 1e-3 }, 1.0);
/// let sim = simulate(&model, &mut controller, &q, &[0.0; 4], &options)?;
/// let last = sim.q_at(sim.len() - 1);
/// assert!(last.iter().zip(&q_end).all(|(a, b)| (a - b).abs() < 1e-6));
/// let _ = gravity_torques(&model, &mut data, &q); // g(q), what holds it still
/// # Ok::<(), kinodyn::Error>(())
/// ```
pub mod prelude {
    pub use crate::dynamics::{
        aba, crba, forward_dynamics, gravity_torques, inverse_dynamics, rnea,
    };
    pub use crate::kinematics::{fk, link_jacobian, task_jacobian, tool_jacobian};
    pub use crate::math::{DMat, DVec, Mat3, Vec3};
    pub use crate::simulation::{self, Integrator, SimOptions, simulate};
    pub use crate::study::{StudySpec, run_study};
    pub use crate::{Data, Error, Model, ReferenceFrame, Result, Se3, load};
}
