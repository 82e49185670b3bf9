//! The command line: one subcommand enum (clap derive).

use clap::{ArgGroup, Args, Parser, Subcommand, ValueEnum};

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
    "  kinodyn traj --profile 4567 --duration 1s --samples 100001\n",
    "  kinodyn robots\n",
    "  kinodyn convert puma560 puma560.urdf\n",
    "  kinodyn dynamics --robot puma560.urdf --q 0,90deg,-90deg,0,0,0\n",
    "  kinodyn bench --robot ur5 --batches 3"))]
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
        "  kinodyn model --robot models/scara.urdf\n",
        "  kinodyn model --robot scara --write my_scara.toml\n\n",
        "Lengths print in mm and angles in deg unless --si; --json is SI."))]
    Model(ModelArgs),
    /// Forward kinematics: the tool pose (T, position, rotation, angle-axis, quaternion, RPY, task coordinates) and every link frame.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn fk --q 800mm,0,90deg,100mm\n  kinodyn fk --robot scara --q 0.8,0,1.5707963,0.1 --json\n",
        "  kinodyn fk --robot models/scara.urdf --q 800mm,0,90deg,100mm\n",
        "  kinodyn fk --robot puma560 --q 0,90deg,-90deg,0,0,0 --tool wrist2 --gravity 0,0,-9.81\n\n",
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
    /// Inverse kinematics: every closed-form branch (SCARA; Puma-class spherical-wrist arms: 8) or distinct numeric solutions (any chain).
    #[command(after_help = concat!(
        "Examples:\n  kinodyn ik --task x=400mm,y=-157.7mm,z=1050mm,phi=90deg\n",
        "  kinodyn ik --robot scara --task x=500mm,y=-200mm,z=900mm,phi=30deg --json\n",
        "  kinodyn ik --pose 400mm,-157.7mm,1050mm,0,-90deg,-90deg --solver numeric\n",
        "  kinodyn ik --pose 400mm,-157.7mm,1050mm,0,0,0 --mask x,y,z --rest 0.7,20deg,60deg,0.1\n\n",
        "--task names the model's task coordinates (the SCARA: x, y, z, phi). --pose is x,y,z,roll,pitch,yaw ",
        "or x,y,z,qw,qx,qy,qz (tool pose in the base frame). --rest Q (one value per joint, with units) is a rest posture: ",
        "on a redundant chain (more joints than matched pose components) the numeric solver, once the pose has converged, ",
        "moves in the Jacobian's null space toward it (the pose is kept), and solutions are listed nearest to it first.\n",
        "--json prints {\"robot\", \"solutions\": [{\"q\" (SI), \"branch\" (null for numeric), \"residual\" (m, rad), ",
        "\"within_limits\", \"iterations\", \"start\" (which start found it, 0 = first), \"total_iterations\"}]}.\n",
        "Exit status: 0 solved, 1 no solution (out of reach, outside the limits, or not converged), 2 invalid input."))]
    Ik(IkArgs),
    /// Inverse dynamics at one state, by Newton-Euler (RNEA) and by Euler-Lagrange, with M(q), C(q, qd), g(q) and the energies.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn dynamics --q 800mm,0,90deg,100mm\n",
        "  kinodyn dynamics --q 800mm,30deg,90deg,100mm --qd 0.5m/s,90deg/s,0,0 --qdd 1m/s^2,0,2rad/s^2,0 --json\n\n",
        "--q, --qd, --qdd take one value per joint with units (m, m/s, m/s^2 for prismatic joints; rad or deg, ",
        "rad/s or deg/s, rad/s^2 or deg/s^2 for revolute ones); --qd and --qdd default to zero. g(q) is the force that ",
        "holds the robot still. Results are SI: N for prismatic joints, N m for revolute ones."))]
    Dynamics(DynamicsArgs),
    /// Joint trajectories: point-to-point profiles (4-5-6-7, 3-4-5, cubic, trapezoidal/LSPB), via points, Cartesian straight lines; summary or CSV file.
    #[command(after_help = concat!(
        "Examples:\n",
        "  kinodyn traj\n",
        "  kinodyn traj --from 0,0,0,0 --to 500mm,60deg,-30deg,-50mm --duration 1s\n",
        "  kinodyn traj --profile 4567 --samples 100001 --out traj.csv\n",
        "  kinodyn traj --profile 345 --duration 500ms --json\n",
        "  kinodyn traj --profile lspb --max-vel 1m/s,90deg/s,90deg/s,0.5m/s --max-acc 2,3,3,1\n",
        "  kinodyn traj --profile 345 --duration auto --max-acc 2m/s^2,180deg/s^2,180deg/s^2,1m/s^2\n",
        "  kinodyn traj --profile cubic --duration 2s --via 250mm,30deg,0,-20mm\n",
        "  kinodyn traj --from 500mm,30deg,60deg,0 --to 700mm,50deg,40deg,50mm --cartesian\n\n",
        "Units: --from, --to and --via take one value per joint, a length for a prismatic joint and an angle for a revolute one ",
        "(800mm, 60deg; bare numbers are m and rad). --duration is a time (1s, 500ms) or `auto`: the shortest duration within ",
        "--max-vel (m/s, mm/s; rad/s, deg/s, rpm; default: the model's velocity limits) and --max-acc (m/s^2, mm/s^2; rad/s^2, ",
        "deg/s^2), `inf` for no limit. Without --duration: auto when --max-vel or --max-acc is given, else 1 s. Samples are at ",
        "t_k = k T / (N - 1). The defaults for the built-in SCARA are the report's motion: from 0,0,0,0 to 500mm,60deg,-30deg,-50mm. ",
        "--out writes a CSV file (SI: s, m, rad and their rates; header `t [s],q1 b1 [m],...`, see docs/file-formats.md) and ",
        "refuses to replace a file unless --force. The summary prints mm and deg unless --si; --json is SI."))]
    Traj(TrajArgs),
    /// The report's case study end to end: trajectory, joint forces by Newton-Euler and Euler-Lagrange, their difference, a forward simulation, plots.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn study\n  kinodyn study --out study-345 --profile 345 --duration 800ms\n",
        "  kinodyn study --samples 1001 --json --out study-small\n\n",
        "Defaults (built-in SCARA): the report's pick-and-place motion, 4-5-6-7 profile from 0,0,0,0 to ",
        "500mm,60deg,-30deg,-50mm in 1 s with 100001 samples. --from/--to take one value per joint with units (800mm, 60deg; ",
        "bare numbers are m and rad); --duration a time (1s, 800ms). Writes --out (default study/; refuses a non-empty folder ",
        "unless --force): trajectory.csv, torques.csv, simulation.csv (SI columns, units in the headers), summary.json, and ",
        "trajectory, torques (Fig. 6) and tracking plots as PNG and SVG, viewer.html (3D viewer, opens from disk) and the stills ",
        "initial.png and final.png (the report's Fig. 4). Forces are N for prismatic joints, N m for revolute ones."))]
    Study(StudyArgs),
    /// See the robot: a self-contained 3D viewer page (HTML, WebGL2) playing a trajectory, and/or a still picture (PNG).
    #[command(after_help = concat!(
        "Examples:\n  kinodyn view --out robot.html\n",
        "  kinodyn view --q 800mm,0,90deg,100mm --png initial.png\n",
        "  kinodyn view --q 500mm,60deg,-30deg,-50mm --png final.png --out final.html\n",
        "  kinodyn view --q 800mm,0,90deg,100mm --png top.png --camera top\n\n",
        "--traj takes a trajectory CSV as `kinodyn traj --out` writes it (the page plays it; --at picks the time of ",
        "--png, a time with units: 0.5s, 200ms); without --traj the robot stands at --q (one value per joint with units, ",
        "800mm, 90deg; default all zero). The page opens from disk, needs no server or network, and shows joint values ",
        "in mm and deg. Existing files are kept unless --force."))]
    View(ViewArgs),
    /// Forward simulation: the robot under recorded torques, tracking a trajectory file with a controller, or passive; hard stops at the joint limits.
    #[command(after_help = concat!(
        "Examples:\n",
        "  kinodyn simulate --passive --duration 500ms\n",
        "  kinodyn simulate --passive --duration 200ms --no-stops --json\n",
        "  kinodyn simulate --passive --duration 1s --integrator rk4 --dt 1ms --samples 101 --out passive.csv\n",
        "  kinodyn simulate --passive --from 500mm,30deg,0,0 --qd0 0,90deg/s,0,0 --duration 300ms --si\n",
        "  kinodyn traj --samples 1001 --out reference.csv --force\n",
        "  kinodyn simulate --track reference.csv --controller feed-forward --samples 101\n\n",
        "Inputs (exactly one): --passive (zero torque); --torques FILE, a CSV with `t [s]` and one column per joint ",
        "(N for prismatic joints, N m for revolute ones), interpolated linearly (--hold: each row until the next), the end ",
        "rows held outside its times; --track FILE, a trajectory CSV as `kinodyn traj --out traj.csv` writes it, followed by ",
        "--controller computed-torque (default; gains from --omega, critically damped: Kp = omega^2, Kd = 2 omega, or ",
        "--kp/--kd in 1/s^2 and 1/s), pd (--kp in N/m or N m/rad, --kd in N s/m or N m s/rad, --gravity-compensation) or ",
        "feed-forward (the reference's inverse dynamics, open loop). For instance, after `kinodyn traj --out traj.csv`: ",
        "`kinodyn simulate --track traj.csv --out sim.csv`. File format: docs/file-formats.md.\n\n",
        "Units: --from and --qd0 take one value per joint (800mm, 60deg; 0.5m/s, 90deg/s; bare numbers are SI). ",
        "--from defaults to the reference's start with --track, else zeros; --qd0 to zeros. --duration and --dt are times ",
        "(1s, 500ms); the duration defaults to the input file's last time (1 s with --passive). Gains are one value for all ",
        "joints or one per joint, SI. The simulation starts at t = 0. Hard stops at the position limits are on unless ",
        "--no-stops; every stop and release is listed. --out writes SI columns (t, q, qd, applied forces, and the tracking ",
        "error with --track) and refuses to replace a file unless --force. Tables print mm and deg unless --si; --json is SI."))]
    Simulate(SimulateArgs),
    /// Mass properties of a closed STL mesh of uniform density: volume, mass, centre of mass, inertia about it.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn mass-properties models/meshes/cube_10mm.stl --density 2700 --unit mm\n",
        "  kinodyn mass-properties models/meshes/cube_10mm.stl --density 2.7g/cm^3 --unit mm --json\n\n",
        "--density takes units (kg/m^3 when bare; g/cm^3); --unit is the file's length unit (m, mm, cm, in). ",
        "The mesh must be closed and outward-oriented. Results are SI, in the file's frame; --json keys volume, mass, ",
        "com, inertia (3x3 row-major)."))]
    MassProperties(MassPropertiesArgs),
    /// Time each kernel on a robot (fk, jacobian, rnea, crba, aba, lagrange): median ns per call over seeded random states.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn bench --robot ur5 --batches 3\n",
        "  kinodyn bench --robot scara --batches 3 --json\n",
        "  kinodyn bench --robot models/scara.urdf --tool quill --batches 3\n\n",
        "Units: times are ns (nanoseconds) per call; ns/joint is ns per call divided by the number of joints. ",
        "Each kernel runs over 256 random states of --seed (q uniform within the position limits, else +-pi rad or ",
        "+-1 m; qd and qdd uniform in +-1; ABA's tau = RNEA of the state), first a warm-up of at least 50 ms that ",
        "sizes the batches, then --batches batches of about 20 ms; the result is the median batch. fk computes every ",
        "link frame and the tool pose; jacobian the tool's geometric Jacobian in world axes (FK included); lagrange the ",
        "Euler-Lagrange inverse dynamics (M, C and g from the link Jacobians). Single thread. --json prints ",
        "{\"robot\", \"dof\", \"fk\", \"jacobian\", \"rnea\", \"crba\", \"aba\", \"lagrange\"} in ns per call. ",
        "Build with --release for meaningful figures."))]
    Bench(BenchArgs),
    /// Convert a robot model between formats: built-in, TOML model file, URDF.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn convert scara scara.urdf\n  kinodyn convert scara.urdf scara_again.toml\n",
        "  kinodyn convert models/scara.toml scara_copy.urdf --force\n\n",
        "OUT's extension picks the format. A URDF has no D-H table, task space, payload or gravity: the export ",
        "folds the D-H frames into joint origins (keeping each D-H link frame as a named frame), merges the payload ",
        "into the tool's link, and records the tool and gravity in a <kinodyn> element that other URDF tools ignore. ",
        "Importing the export gives the same kinematics and dynamics. Existing files are kept unless --force. ",
        "Units: URDF values are SI (m, rad, kg, kg m^2), and so are the numbers the TOML writer writes."))]
    Convert(ConvertArgs),
    /// Exact closed forms of a D-H robot: FK, Jacobians or Euler–Lagrange dynamics, as text, LaTeX or source code.
    #[command(after_help = concat!(
        "Examples:\n  kinodyn symbolic --what fk\n  kinodyn symbolic --robot puma560 --what dynamics --symbolic-params\n",
        "  kinodyn symbolic --what dynamics --format rust --out scara_dynamics.rs\n",
        "  kinodyn symbolic --what jacobian --format latex\n\n",
        "Every constant is exact: lengths and masses as the decimals the model gives (257.7 mm is 2577/10000 m), ",
        "angles that are multiples of 15 deg as exact sines and cosines (with sqrt(2), sqrt(3)); other constant angles ",
        "stay symbolic inside sin and cos. With --symbolic-params the lengths (a2, d1), masses (m2), centres of mass ",
        "(r2x), inertias (I2xx), armatures (Ja2) and friction (Fv2, Fc2) stay named, with their values listed. ",
        "Text and LaTeX show FK and Jacobian lengths in mm unless --si; dynamics and code are SI. ",
        "Joint rates print as b1', accelerations as b1''. ",
        "Code: C and the Jacobians are the expanded closed forms, each angle sum's sine and cosine formed once; ",
        "FK, M, g and tau are the robot's own transform products and Newton–Euler recursion as straight-line code ",
        "(zeros and ones folded, common subexpressions shared) where that is shorter, as each function's comment says."))]
    Symbolic(SymbolicArgs),
}

/// `--robot` and the options that adjust it, shared by the commands that take a model.
#[derive(Debug, Args)]
pub struct RobotArg {
    /// A built-in model name (see `kinodyn robots`), a model file (.toml) or a URDF file (.urdf).
    #[arg(
        long,
        default_value = "scara",
        value_name = "NAME|FILE",
        help_heading = "Robot"
    )]
    pub robot: String,
    #[command(flatten)]
    pub opts: RobotOptions,
}

/// The options that adjust a loaded robot (`--tool`, `--gravity`) and select a URDF's chain.
#[derive(Debug, Args)]
pub struct RobotOptions {
    /// The tool frame: a link name or a named fixed frame of the model (default: the model's tool; for a URDF, the chain's last link).
    #[arg(long, value_name = "FRAME", help_heading = "Robot")]
    pub tool: Option<String>,
    /// Gravity in the world frame, `gx,gy,gz` (m/s^2 when bare; `0,0,-1g0`). Default: the model's; (0, 0, -9.81) for a URDF.
    #[arg(
        long,
        value_name = "GX,GY,GZ",
        allow_hyphen_values = true,
        help_heading = "Robot"
    )]
    pub gravity: Option<String>,
    /// URDF only: where `package://NAME/...` mesh paths point, `NAME=DIR` (repeatable).
    #[arg(long = "package-path", value_name = "NAME=DIR", help_heading = "Robot")]
    pub package_path: Vec<String>,
    /// URDF only: the link that becomes the base of the chain (default: the root link).
    #[arg(long = "base-link", value_name = "LINK", help_heading = "Robot")]
    pub base_link: Option<String>,
    /// URDF only: keep the chain from the base link to this link; joints off it are locked at zero (their mass rides along).
    #[arg(long = "tip-link", value_name = "LINK", help_heading = "Robot")]
    pub tip_link: Option<String>,
    /// URDF only: the base link moves freely, carried by a free-flyer joint `root_joint` (q: x, y, z and the quaternion qw, qx, qy, qz; qd: the base's linear and angular velocity in its own axes).
    #[arg(long = "floating-base", help_heading = "Robot")]
    pub floating_base: bool,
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

/// Arguments of `kinodyn mass-properties`.
#[derive(Debug, Args)]
pub struct MassPropertiesArgs {
    /// The STL file (binary or ASCII).
    pub file: std::path::PathBuf,
    /// Density, e.g. 2700 (kg/m^3) or 2.7g/cm^3.
    #[arg(long, allow_hyphen_values = true)]
    pub density: String,
    /// Length unit of the file's coordinates (m, mm, cm, in).
    #[arg(long, default_value = "m")]
    pub unit: String,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `kinodyn convert`.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The robot: a built-in name, a model file (.toml) or a URDF (.urdf).
    #[arg(value_name = "IN")]
    pub input: String,
    /// The file to write; its extension picks the format (.toml or .urdf).
    #[arg(value_name = "OUT")]
    pub output: std::path::PathBuf,
    #[command(flatten)]
    pub opts: RobotOptions,
    /// Replace OUT if it exists.
    #[arg(long)]
    pub force: bool,
}

/// Arguments of `kinodyn bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Timed batches per kernel (about 20 ms each); the result is their median.
    #[arg(long, default_value_t = 15, allow_hyphen_values = true)]
    pub batches: i64,
    /// Seed of the random states.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print JSON (ns per call) instead of a table.
    #[arg(long)]
    pub json: bool,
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
    /// Joint values, comma separated, one per joint in joint order (e.g. `800mm,0,90deg,100mm`); a joint of more coordinates takes them all (a free-flyer `x,y,z,qw,qx,qy,qz`, a spherical joint its quaternion `qw,qx,qy,qz`).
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
    #[arg(long, default_value_t = 1e-9, allow_hyphen_values = true)]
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
    /// Wrench the environment exerts on the tool, `fx,fy,fz,mx,my,mz`: forces then moments, with units (`10N,0,0,0,0,2Nm`; a bare number is N or N m), base axes, moment about the tool point.
    #[arg(long, value_name = "W", allow_hyphen_values = true)]
    pub wrench: Option<String>,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// Arguments of `kinodyn study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Start configuration, one value per joint (default: the report's 0,0,0,0).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// End configuration, one value per joint (default: the report's 500mm,60deg,-30deg,-50mm).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Point-to-point profile (4567, 345 or cubic; the study's feed-forward needs a smooth profile, not lspb).
    #[arg(long, value_enum, default_value = "4567")]
    pub profile: ProfileArg,
    /// Duration of the motion, a time with units (default 1s).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Number of samples over the motion, both ends included.
    #[arg(long, default_value_t = 100_001, allow_hyphen_values = true)]
    pub samples: i64,
    /// Output folder.
    #[arg(long, default_value = "study", value_name = "DIR")]
    pub out: std::path::PathBuf,
    /// Replace a non-empty output folder.
    #[arg(long)]
    pub force: bool,
    /// Skip the plots, the viewer and the stills: CSV and JSON only, streamed a block of samples at a time in bounded memory (10 million samples in about 26 MB).
    #[arg(long)]
    pub no_plots: bool,
    /// Print the summary as JSON (SI) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `kinodyn view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// A trajectory CSV to play (as written by `kinodyn traj --out`).
    #[arg(long, value_name = "CSV", conflicts_with = "q")]
    pub traj: Option<std::path::PathBuf>,
    /// A fixed configuration, one value per joint (e.g. `800mm,0,90deg,100mm`).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Write the viewer page here (.html).
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
    /// Write a still picture here (.png), at --at.
    #[arg(long, value_name = "FILE")]
    pub png: Option<std::path::PathBuf>,
    /// Time of the still picture along --traj (default 0).
    #[arg(long, value_name = "T", requires = "png")]
    pub at: Option<String>,
    /// Camera of the still picture: iso, front, side, top, or a view direction x,y,z (world frame).
    #[arg(
        long,
        default_value = "iso",
        value_name = "VIEW",
        allow_hyphen_values = true
    )]
    pub camera: String,
    /// Most frames embedded in the page (the trajectory's samples are thinned to this).
    #[arg(long, default_value_t = 1001)]
    pub frames: usize,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

/// Which IK solver to use.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SolverArg {
    /// The closed form where the model has one (SCARA, Puma-class arms), else numeric.
    Auto,
    /// The closed form (the SCARA's eqs 11-14, or Puma-class spherical-wrist arms: 8 branches); an error for other models.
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
    /// Rest posture, one value per joint with units: the null-space objective of a redundant chain (numeric solver); solutions are sorted nearest to it first.
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub rest: Option<String>,
    /// Gain of the --rest objective: the fraction of the remaining null-space distance moved per step, in (0, 1].
    #[arg(long, value_name = "K", default_value_t = 1.0)]
    pub rest_gain: f64,
    /// Random restarts of the numeric solver after its first start (the --initial guess, else the mid-range posture).
    #[arg(long, default_value_t = 8)]
    pub restarts: usize,
    /// Seed of the random restarts.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Residual below which a numeric solution counts as converged (SI: m and rad).
    #[arg(long, default_value_t = 1e-10, allow_hyphen_values = true)]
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

/// Arguments of `kinodyn symbolic`.
#[derive(Debug, Args)]
pub struct SymbolicArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// What to derive.
    #[arg(long, value_enum, default_value = "fk")]
    pub what: SymbolicWhat,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: SymbolicFormat,
    /// Keep the model's lengths, masses and inertias as named parameters (a2, m2, I2xx, ...).
    #[arg(long)]
    pub symbolic_params: bool,
    /// Show lengths in m (text and LaTeX show FK and Jacobian lengths in mm).
    #[arg(long)]
    pub si: bool,
    /// Write to this file instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
    /// Replace an existing --out file.
    #[arg(long)]
    pub force: bool,
}

/// What `kinodyn symbolic` derives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SymbolicWhat {
    /// Tool position, rotation and task coordinates.
    Fk,
    /// Geometric Jacobian of the tool (base axes) and the task Jacobian.
    Jacobian,
    /// M(q), C(q, qd) (Christoffel), g(q) and tau per joint.
    Dynamics,
}

/// Output format of `kinodyn symbolic`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SymbolicFormat {
    /// Readable text in the report's notation.
    Text,
    /// LaTeX equations.
    Latex,
    /// A Rust module of `pub fn`s.
    Rust,
    /// C99 functions.
    C,
    /// Python functions.
    Python,
    /// A MATLAB/Octave function file: its entry function (`scara_dynamics`,
    /// save as `scara_dynamics.m`) returns every quantity, shaped.
    Matlab,
}

/// The time law of `kinodyn traj`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ProfileArg {
    /// 4-5-6-7 polynomial: zero velocity, acceleration and jerk at both ends (the report's eq 25).
    #[value(name = "4567")]
    P4567,
    /// 3-4-5 quintic: zero velocity and acceleration at both ends.
    #[value(name = "345")]
    P345,
    /// Cubic: zero velocity at both ends (the only profile with --via).
    Cubic,
    /// Trapezoidal velocity (linear segment with parabolic blends), synchronised joints; needs --max-acc.
    Lspb,
}

/// Arguments of `kinodyn traj`.
#[derive(Debug, Args)]
pub struct TrajArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Start configuration, one value per joint (default for the built-in SCARA: 0,0,0,0).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// End configuration, one value per joint (default for the built-in SCARA: 500mm,60deg,-30deg,-50mm).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// A via point between --from and --to (repeat for more; cubic segments of equal duration).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub via: Vec<String>,
    /// Time law (default 4567; cubic with --via).
    #[arg(long, value_enum)]
    pub profile: Option<ProfileArg>,
    /// Duration with a unit (`1s`, `500ms`), or `auto` for the shortest within the limits.
    #[arg(long, value_name = "TIME|auto", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Joint speed limits, one per joint (`1m/s,90deg/s,...`; `inf` for none); default: the model's.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub max_vel: Option<String>,
    /// Joint acceleration limits, one per joint (`2m/s^2,180deg/s^2,...`; `inf` for none).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub max_acc: Option<String>,
    /// Number of samples, evenly over [0, T], at least 2.
    #[arg(long, default_value_t = 100001, allow_hyphen_values = true)]
    pub samples: i64,
    /// Move the tool on a straight line between its poses at --from and --to (IK at every sample).
    #[arg(long)]
    pub cartesian: bool,
    /// Write the samples as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
    /// Allow --out to replace an existing file.
    #[arg(long, requires = "out")]
    pub force: bool,
    /// Accept --from/--to/--via outside the joint position limits (and Cartesian samples outside them).
    #[arg(long)]
    pub ignore_limits: bool,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// The controller of `kinodyn simulate --track`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ControllerArg {
    /// Inverse dynamics of the measured state with the PD-corrected reference acceleration.
    ComputedTorque,
    /// Joint PD on the reference (optionally with gravity compensation).
    Pd,
    /// Open loop: the inverse dynamics of the reference.
    FeedForward,
}

/// The integrator of `kinodyn simulate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum IntegratorArg {
    /// Adaptive Dormand-Prince 5(4) with dense output (--rtol, --atol).
    Dp,
    /// Classical Runge-Kutta 4, fixed step --dt.
    Rk4,
    /// Semi-implicit (symplectic) Euler, fixed step --dt.
    Euler,
}

/// Arguments of `kinodyn simulate`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("input").required(true).args(["torques", "track", "passive"])))]
pub struct SimulateArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Joint torques over time: CSV with `t [s]` and one column per joint (N or N m).
    #[arg(long, value_name = "FILE")]
    pub torques: Option<std::path::PathBuf>,
    /// A trajectory CSV (as written by `kinodyn traj --out`) to track with --controller.
    #[arg(long, value_name = "FILE")]
    pub track: Option<std::path::PathBuf>,
    /// No joint torques: the robot moves under gravity alone.
    #[arg(long)]
    pub passive: bool,
    /// The tracking controller (with --track).
    #[arg(long, value_enum, requires = "track")]
    pub controller: Option<ControllerArg>,
    /// Hold each torque row until the next (zero-order hold) instead of interpolating linearly.
    #[arg(long, requires = "torques")]
    pub hold: bool,
    /// Initial configuration, one value per joint (default: the reference's start with --track, else zeros).
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// Initial joint velocities, one per joint (default zero), e.g. `0,90deg/s,0,0`.
    #[arg(long, value_name = "QD", allow_hyphen_values = true)]
    pub qd0: Option<String>,
    /// Simulated time, with units (`1s`, `500ms`); default: the input file's last time, 1 s with --passive.
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Integration method.
    #[arg(long, value_enum, default_value = "dp")]
    pub integrator: IntegratorArg,
    /// Step of rk4 and euler, a time with units (default 1ms).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// Relative tolerance of dp.
    #[arg(long, value_name = "TOL", allow_hyphen_values = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of dp (m, rad and their rates).
    #[arg(long, value_name = "TOL", allow_hyphen_values = true)]
    pub atol: Option<f64>,
    /// Number of output samples, evenly over [0, duration], at least 2.
    #[arg(long, default_value_t = 1001, allow_hyphen_values = true)]
    pub samples: i64,
    /// Position gains, one for all joints or one per joint (computed-torque: 1/s^2; pd: N/m or N m/rad).
    #[arg(
        long,
        value_name = "LIST",
        allow_hyphen_values = true,
        requires = "track"
    )]
    pub kp: Option<String>,
    /// Velocity gains, one for all joints or one per joint (computed-torque: 1/s; pd: N s/m or N m s/rad).
    #[arg(
        long,
        value_name = "LIST",
        allow_hyphen_values = true,
        requires = "track"
    )]
    pub kd: Option<String>,
    /// Natural frequency of computed-torque, critically damped (default 20rad/s).
    #[arg(long, value_name = "W", allow_hyphen_values = true, requires = "track", conflicts_with_all = ["kp", "kd"])]
    pub omega: Option<String>,
    /// Add the gravity torques g(q) to the pd controller.
    #[arg(long, requires = "track")]
    pub gravity_compensation: bool,
    /// Ignore the position limits (no hard stops).
    #[arg(long)]
    pub no_stops: bool,
    /// Write the simulated samples as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
    /// Allow --out to replace an existing file.
    #[arg(long, requires = "out")]
    pub force: bool,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[cfg(test)]
mod tests {
    #[test]
    fn clap_definition_is_consistent() {
        use clap::CommandFactory;
        super::Cli::command().debug_assert();
    }
}
