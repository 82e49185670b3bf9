//! The crate's one error type. Every variant says what was wrong, where, and
//! (where one exists) what to do instead.
//!
//! Each message is complete on its own: a variant that wraps another error
//! (`cause`) shows it in its message and also returns it from
//! [`std::error::Error::source`], so a program can inspect it as a value. A
//! printer that walks the source chain should skip a source whose text ends
//! the message before it (`kinodyn`'s command line does).

/// Result alias for kinodyn.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong on input the caller gave.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A model failed validation; `location` names the joint or link and field.
    #[error("invalid model: {location}: {msg}")]
    InvalidModel {
        /// e.g. `link 2 (upper_arm) inertia`.
        location: String,
        /// What is wrong with it.
        msg: String,
    },
    /// A quantity such as `"800 mm"` could not be read.
    #[error("cannot read `{input}`: {msg}")]
    Quantity {
        /// The text as given.
        input: String,
        /// Why, with the accepted units.
        msg: String,
    },
    /// A model or data file could not be parsed.
    #[error("{file}{}: {msg}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// File name (or `<string>`).
        file: String,
        /// 1-based line, where known.
        line: Option<usize>,
        /// What is wrong.
        msg: String,
    },
    /// A joint vector of the wrong length.
    #[error("expected {expected} joint values ({names}), got {got}")]
    JointCount {
        /// The model's number of joints.
        expected: usize,
        /// How many were given.
        got: usize,
        /// The joint names, comma separated (the coordinates' names when
        /// `per_coordinate`).
        names: String,
        /// The model has multi-coordinate or mimic joints: one value per
        /// configuration or velocity coordinate, not per joint.
        per_coordinate: bool,
    },
    /// A joint value outside the joint's position limits.
    #[error("joint {joint} ({name}) = {value} is outside its limits [{min}, {max}] (SI units)")]
    JointLimit {
        /// 1-based joint number.
        joint: usize,
        /// Joint name.
        name: String,
        /// The value (m or rad).
        value: f64,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
    /// A non-finite number where a finite one is required.
    #[error("{what} is not finite ({value})")]
    NotFinite {
        /// What the number is.
        what: String,
        /// The value.
        value: f64,
    },
    /// An IK target no configuration can reach.
    #[error("target is out of reach by {distance:.6} m: {msg}")]
    OutOfReach {
        /// How far outside the reachable set, metres.
        distance: f64,
        /// Which condition fails.
        msg: String,
    },
    /// An IK pose target whose orientation no configuration can reach (e.g. a
    /// tilt of the SCARA's tool, which only turns about its revolute axes).
    #[error("target orientation is out of reach by {angle:.6} rad: {msg}")]
    UnreachableOrientation {
        /// Angle between the target orientation and the nearest reachable one, rad.
        angle: f64,
        /// Which condition fails.
        msg: String,
    },
    /// Solutions exist but none is inside the joint limits.
    #[error("no inverse-kinematics solution within the joint limits: {msg}")]
    NoSolutionWithinLimits {
        /// Which branches break which limits.
        msg: String,
    },
    /// The numeric IK solver did not reach the tolerance.
    #[error(
        "inverse kinematics did not converge: best residual {residual:.3e} (tolerance {tolerance:.1e}) after {restarts} starts; the target may be unreachable or singular"
    )]
    IkNotConverged {
        /// Smallest residual reached.
        residual: f64,
        /// Tolerance asked for.
        tolerance: f64,
        /// Configuration with the smallest residual.
        best_q: Vec<f64>,
        /// Number of starts tried.
        restarts: usize,
    },
    /// A sample of a Cartesian path that inverse kinematics cannot reach
    /// (out of reach, outside the joint limits, or not converged).
    #[error("the Cartesian path is unreachable at t = {time} s (sample {sample}): {pose}: {cause}")]
    UnreachablePathSample {
        /// 0-based sample index.
        sample: usize,
        /// Time of the sample, s.
        time: f64,
        /// The target of that sample, e.g. `tool at x = 0.4 m, ...` (SI).
        pose: String,
        /// Why inverse kinematics failed there.
        #[source]
        cause: Box<Error>,
    },
    /// An adaptive integrator's step-size controller asked for a step below
    /// the floor `h_min` (the problem is stiff or the solution is singular).
    #[error(
        "integration stopped at t = {t} s: the step size controller wants h = {h:.3e} s, below the minimum step {h_min:.3e} s (stiff or singular problem; lower h_min, loosen the tolerances or use an implicit method)"
    )]
    StepTooSmall {
        /// Time reached, s.
        t: f64,
        /// The step the controller asked for, s.
        h: f64,
        /// The floor, s.
        h_min: f64,
    },
    /// The integrator reached its step cap before the end time.
    #[error(
        "integration stopped at t = {t} s after {steps} steps (the maximum); raise max_steps or loosen the tolerances"
    )]
    TooManySteps {
        /// Time reached, s.
        t: f64,
        /// Steps taken.
        steps: usize,
    },
    /// A long computation was stopped before it ended (by its caller: a
    /// sink that stopped taking results, an interrupt).
    #[error("interrupted before the end")]
    Interrupted,
    /// The integrated state stopped being finite (the motion diverged).
    #[error("the state became non-finite at t = {t} s: {what} = {value}")]
    NonFiniteState {
        /// Time of the step (or evaluation) that produced it, s.
        t: f64,
        /// Which component.
        what: StateComponent,
        /// The value (NaN or infinite).
        value: f64,
    },
    /// A time-series file with the wrong number of value columns.
    #[error(
        "{file}:{line}: expected `t [s]` and {expected} value columns, found {found}: {header}{}",
        columns.as_ref().map(|c| format!(" ({c})")).unwrap_or_default()
    )]
    ColumnCount {
        /// File name (or `<string>`).
        file: String,
        /// 1-based line of the header.
        line: usize,
        /// Value columns expected (not counting the time).
        expected: usize,
        /// Value columns found.
        found: usize,
        /// The header as written, cells joined by commas.
        header: String,
        /// What the value columns stand for, when the caller says (e.g.
        /// `one torque column per joint: q1, q2`); shown in parentheses.
        columns: Option<String>,
    },
    /// The requested operation does not apply to this model.
    #[error("{0}")]
    Unsupported(String),
    /// A triangle mesh that does not bound a solid (open or inconsistently
    /// oriented edges, inward faces), e.g. `mesh is not closed: 12 open edges`.
    #[error("{0}")]
    InvalidMesh(String),
    /// An argument is invalid (sizes, names, options).
    #[error("{0}")]
    InvalidArgument(String),
    /// Reading or writing a file failed.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        #[source]
        cause: std::io::Error,
    },
}

/// A component of an integrated state that stopped being finite
/// ([`Error::NonFiniteState`]). Indices are 0-based; the message numbers
/// joints from 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum StateComponent {
    /// Entry `i` of the integrator's state `x` (`x[i]`).
    State(usize),
    /// Entry `i` of the state's derivative (`f(t, x)[i]`).
    Derivative(usize),
    /// The position of joint `i` (`q{i+1} (joint {i+1})`).
    Position(usize),
    /// The velocity of joint `i` (`qd{i+1} (joint {i+1})`).
    Velocity(usize),
    /// The acceleration of joint `i` (`qdd{i+1} (joint {i+1})`).
    Acceleration(usize),
}

impl StateComponent {
    /// The component of a mechanical system with `n` joints, whose state is
    /// `x = [q; qd]` (so `x' = [qd; qdd]`), named by joint.
    pub fn of_joints(self, n: usize) -> Self {
        use StateComponent::*;
        match self {
            State(i) if i < n => Position(i),
            State(i) => Velocity(i - n),
            Derivative(i) if i < n => Velocity(i),
            Derivative(i) => Acceleration(i - n),
            joint => joint,
        }
    }
}

impl std::fmt::Display for StateComponent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (name, j) = match *self {
            StateComponent::State(i) => return write!(f, "x[{i}]"),
            StateComponent::Derivative(i) => return write!(f, "f(t, x)[{i}]"),
            StateComponent::Position(j) => ("q", j + 1),
            StateComponent::Velocity(j) => ("qd", j + 1),
            StateComponent::Acceleration(j) => ("qdd", j + 1),
        };
        write!(f, "{name}{j} (joint {j})")
    }
}

impl Error {
    /// Shorthand for [`Error::InvalidModel`].
    pub fn model(location: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::InvalidModel {
            location: location.into(),
            msg: msg.into(),
        }
    }
}
