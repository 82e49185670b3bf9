//! The command line: one subcommand enum (clap derive).

use clap::{Args, Parser, Subcommand, ValueEnum};

/// kinodyn: kinematics and dynamics of serial robot manipulators.
#[derive(Debug, Parser)]
#[command(name = "kinodyn", version, about, after_help = concat!(
    "Units: values take units (`800mm`, `90deg`); bare numbers are SI. Tables print mm and deg \
     unless --si; --json is SI.\n\n",
    "Examples:\n",
    "  kinodyn fk --q 800mm,0,90deg,100mm\n",
    "  kinodyn jacobian --q 800mm,30deg,90deg,100mm --json\n",
    "  kinodyn ik --task x=400mm,y=-157.7mm,z=1050mm,phi=90deg\n",
    "  kinodyn model --robot scara\n",
    "  kinodyn robots"))]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the built-in robot models.
    #[command(after_help = "Example:\n  kinodyn robots\n  kinodyn robots --json")]
    Robots(RobotsArgs),
    /// Show a robot model: D-H table, joints and limits, inertias, gravity, task space; or write it as a model file.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn model --robot scara\n  kinodyn model --robot models/scara.toml --json\n",
        "  kinodyn model --robot scara --write my_scara.toml\n\n",
        "Lengths print in mm and angles in deg unless --si; --json is SI."))]
    Model(ModelArgs),
    /// Forward kinematics: the tool pose (T, position, rotation, angle-axis, quaternion, RPY, task coordinates) and every link frame.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn fk --q 800mm,0,90deg,100mm\n  kinodyn fk --robot scara --q 0.8,0,1.5707963,0.1 --json\n\n",
        "--q takes one value per joint, in joint order: a length for a prismatic joint, an angle for a revolute one; ",
        "bare numbers are SI (m, rad). RPY is R = Rz(yaw) Ry(pitch) Rx(roll). Tables print mm and deg unless --si; --json is SI ",
        "(T is 4x4 row-major in metres, quaternion [w, x, y, z])."))]
    Fk(FkArgs),
    /// Jacobians: geometric 6 x n (base and tool axes), the task Jacobian, and their measures (determinant, manipulability, condition number, singularity).
    #[command(after_help = concat!(
        "Examples:\n  kinodyn jacobian --q 800mm,30deg,90deg,100mm\n  kinodyn jacobian --q 800mm,30deg,90deg,100mm --json\n",
        "  kinodyn jacobian --q 800mm,30deg,90deg,100mm --link 2\n\n",
        "Rows vx vy vz wx wy wz; columns are the joints in their own variables (flips included). Jacobians are printed in SI ",
        "(m/s and rad/s per m/s or rad/s of joint rate) in every mode. The geometric Jacobian is taken at the tool point ",
        "(or the link frame's origin with --link)."))]
    Jacobian(JacobianArgs),
    /// Inverse kinematics: every closed-form branch (SCARA) or distinct numeric solutions (any chain).
    #[command(after_help = concat!(
        "Examples:\n  kinodyn ik --task x=400mm,y=-157.7mm,z=1050mm,phi=90deg\n",
        "  kinodyn ik --robot scara --task x=500mm,y=-200mm,z=900mm,phi=30deg --json\n",
        "  kinodyn ik --pose 400mm,-157.7mm,1050mm,0,-90deg,-90deg --solver numeric\n\n",
        "--task names the model's task coordinates (the SCARA: x, y, z, phi). --pose is x,y,z,roll,pitch,yaw ",
        "or x,y,z,qw,qx,qy,qz (tool pose in the base frame). Exit status: 0 solved, 1 no solution (out of reach, ",
        "outside the limits, or not converged), 2 invalid input."))]
    Ik(IkArgs),
    /// Inverse dynamics at one state, by Newton-Euler (RNEA) and by Euler-Lagrange, with M(q), C(q, qd), g(q) and the energies.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn dynamics --q 800mm,0,90deg,100mm\n",
        "  kinodyn dynamics --q 800mm,30deg,90deg,100mm --qd 0.5m/s,90deg/s,0,0 --qdd 1m/s^2,0,2rad/s^2,0 --json\n\n",
        "--q, --qd, --qdd take one value per joint with units (m, m/s, m/s^2 for prismatic joints; rad or deg, ",
        "rad/s or deg/s, rad/s^2 or deg/s^2 for revolute ones); --qd and --qdd default to zero. g(q) is the force that ",
        "holds the robot still. Results are SI: N for prismatic joints, N m for revolute ones."))]
    Dynamics(DynamicsArgs),
}

/// `--robot`, shared by the commands that take a model.
#[derive(Debug, Args)]
pub struct RobotArg {
    /// A built-in model name (see `kinodyn robots`) or a path to a model file (.toml).
    #[arg(long, default_value = "scara", value_name = "NAME|FILE")]
    pub robot: String,
}

/// Output options shared by every command.
#[derive(Debug, Args)]
pub struct OutputArgs {
    /// Print JSON (SI units) instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Print tables in SI (m, rad) instead of mm and deg.
    #[arg(long)]
    pub si: bool,
}

/// Arguments of `kinodyn robots`.
#[derive(Debug, Args)]
pub struct RobotsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `kinodyn model`.
#[derive(Debug, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    #[command(flatten)]
    pub out: OutputArgs,
    /// Write the model as a TOML model file to this path (refuses to replace a file unless --force).
    #[arg(long, value_name = "FILE")]
    pub write: Option<std::path::PathBuf>,
    /// Allow --write to replace an existing file.
    #[arg(long, requires = "write")]
    pub force: bool,
}

/// `--q` and `--ignore-limits`, shared by the commands that take a configuration.
#[derive(Debug, Args)]
pub struct JointArgs {
    /// Joint values, comma separated, one per joint in joint order (e.g. `800mm,0,90deg,100mm`).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub q: String,
    /// Accept joint values outside the model's position limits.
    #[arg(long)]
    pub ignore_limits: bool,
}

/// Arguments of `kinodyn fk`.
#[derive(Debug, Args)]
pub struct FkArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    #[command(flatten)]
    pub joints: JointArgs,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// The frame a Jacobian is printed in.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum FrameArg {
    /// Base (world) axes at the tool point.
    Base,
    /// Tool (or link) axes.
    Tool,
    /// Both.
    Both,
}

/// Arguments of `kinodyn jacobian`.
#[derive(Debug, Args)]
pub struct JacobianArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    #[command(flatten)]
    pub joints: JointArgs,
    /// Jacobian of link N's frame (1-based) instead of the tool.
    #[arg(long, value_name = "N")]
    pub link: Option<usize>,
    /// Which frame's axes the geometric Jacobian is printed in.
    #[arg(long, value_enum, default_value = "both")]
    pub frame: FrameArg,
    /// Singularity tolerance: singular when sigma_min <= tol * max(1, sigma_max).
    #[arg(long, default_value_t = 1e-9)]
    pub tolerance: f64,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// Arguments of `kinodyn dynamics`.
#[derive(Debug, Args)]
pub struct DynamicsArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    #[command(flatten)]
    pub joints: JointArgs,
    /// Joint velocities, one per joint (default zero), e.g. `0.5m/s,90deg/s,0,0`.
    #[arg(long, value_name = "QD", allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// Joint accelerations, one per joint (default zero), e.g. `1m/s^2,0,2rad/s^2,0`.
    #[arg(long, value_name = "QDD", allow_hyphen_values = true)]
    pub qdd: Option<String>,
    /// Wrench the environment exerts on the tool, `fx,fy,fz,mx,my,mz` in N and N m, base axes, moment about the tool point.
    #[arg(long, value_name = "W", allow_hyphen_values = true)]
    pub wrench: Option<String>,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// Which IK solver to use.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SolverArg {
    /// The closed form where the model has one, else numeric.
    Auto,
    /// The closed form (the SCARA's eqs 11-14); an error for other models.
    Analytic,
    /// Damped least squares / Levenberg-Marquardt with restarts.
    Numeric,
}

/// Arguments of `kinodyn ik`.
#[derive(Debug, Args)]
pub struct IkArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Task-space target, `name=value` per task coordinate (e.g. `x=400mm,y=-157.7mm,z=1050mm,phi=90deg`).
    #[arg(
        long,
        value_name = "TASK",
        allow_hyphen_values = true,
        conflicts_with = "pose",
        required_unless_present = "pose"
    )]
    pub task: Option<String>,
    /// Tool pose target: `x,y,z,roll,pitch,yaw` or `x,y,z,qw,qx,qy,qz` (numeric solver).
    #[arg(long, value_name = "POSE", allow_hyphen_values = true)]
    pub pose: Option<String>,
    /// Solver.
    #[arg(long, value_enum, default_value = "auto")]
    pub solver: SolverArg,
    /// Initial guess for the numeric solver, one value per joint.
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub initial: Option<String>,
    /// Random restarts of the numeric solver after its first start (the --initial guess, else the mid-range posture).
    #[arg(long, default_value_t = 8)]
    pub restarts: usize,
    /// Seed of the random restarts.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Residual below which a numeric solution counts as converged (SI: m and rad).
    #[arg(long, default_value_t = 1e-10)]
    pub tolerance: f64,
    /// Pose components the numeric solver matches, a subset of `x,y,z,rx,ry,rz` (default all).
    #[arg(long, value_name = "LIST")]
    pub mask: Option<String>,
    /// Report solutions outside the joint limits too.
    #[arg(long)]
    pub ignore_limits: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

#[cfg(test)]
mod tests {
    #[test]
    fn clap_definition_is_consistent() {
        use clap::CommandFactory;
        super::Cli::command().debug_assert();
    }
}
