//! One file per subcommand: resolve arguments, call the library, hand the result to `output`.

mod bench;
mod convert;
mod dynamics;
mod fk;
mod ik;
mod jacobian;
mod mass_properties;
mod model;
mod robots;
mod sim_csv;
mod simulate;
mod study;
pub use study::abandon_on_interrupt;
mod symbolic;
mod traj;
mod view;

use crate::cli::{Cli, Command};
use anyhow::Context;

/// A progress bar on stderr (hidden when stderr is not a terminal).
fn progress_bar() -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(1000);
    let style = indicatif::ProgressStyle::with_template(
        "{spinner} {msg:<12} [{bar:40}] {percent:>3}%  {elapsed_precise}",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Robots(a) => robots::run(&a),
        Command::Model(a) => model::run(&a),
        Command::Fk(a) => fk::run(&a),
        Command::Jacobian(a) => jacobian::run(&a),
        Command::Ik(a) => ik::run(&a),
        Command::Dynamics(a) => dynamics::run(&a),
        Command::Traj(a) => traj::run(&a),
        Command::Study(a) => study::run(&a),
        Command::View(a) => view::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::MassProperties(a) => mass_properties::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Convert(a) => convert::run(&a),
        Command::Symbolic(a) => symbolic::run(&a),
    }
}

/// Loads `--robot` (a built-in name, a TOML model file or a URDF) with its
/// options: the URDF chain and package paths, then `--tool` and `--gravity`.
/// Import warnings (skipped meshes, ...) go to stderr.
pub fn load_robot(args: &crate::cli::RobotArg) -> anyhow::Result<kinodyn::Model> {
    load_robot_spec(&args.robot, &args.opts)
}

/// [`load_robot`] for a robot given by `spec` rather than `--robot`.
pub fn load_robot_spec(
    spec: &str,
    args: &crate::cli::RobotOptions,
) -> anyhow::Result<kinodyn::Model> {
    load_robot_showing(spec, args, 3)
}

/// [`load_robot_spec`], printing at most `shown` import warnings and a count
/// of the rest (`kinodyn model` prints them all).
pub fn load_robot_showing(
    spec: &str,
    args: &crate::cli::RobotOptions,
    shown: usize,
) -> anyhow::Result<kinodyn::Model> {
    let is_urdf = std::path::Path::new(spec)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
    if !is_urdf {
        for (given, name) in [
            (args.base_link.is_some(), "--base-link"),
            (args.tip_link.is_some(), "--tip-link"),
            (!args.package_path.is_empty(), "--package-path"),
        ] {
            if given {
                anyhow::bail!(
                    "{name} applies to a URDF robot only, and {spec} is not a .urdf file"
                );
            }
        }
    }
    let mut package_paths = Vec::new();
    for p in &args.package_path {
        let Some((name, dir)) = p
            .split_once('=')
            .filter(|(n, d)| !n.is_empty() && !d.is_empty())
        else {
            anyhow::bail!(
                "--package-path \"{p}\": expected NAME=DIR, e.g. my_robot_description=./share/my_robot_description"
            );
        };
        package_paths.push((name.to_string(), std::path::PathBuf::from(dir)));
    }
    let opts = kinodyn::library::LoadOptions {
        urdf: kinodyn::io::urdf::UrdfOptions {
            base_link: args.base_link.clone(),
            tip_link: args.tip_link.clone(),
            package_paths,
            floating_base: args.floating_base,
        },
    };
    let (mut model, warnings) = match kinodyn::library::load_robot_with(spec, &opts) {
        // a model file's validation error names the link and field; say which file too
        Err(e @ kinodyn::Error::InvalidModel { .. })
            if kinodyn::library::RobotSpec::of(spec) == kinodyn::library::RobotSpec::ModelFile =>
        {
            return Err(anyhow::Error::new(e).context(spec.to_string()));
        }
        r => r?,
    };
    // each warning names the file and line; a vendor URDF can give dozens
    for w in warnings.iter().take(shown) {
        crate::output::warn(w);
    }
    if warnings.len() > shown {
        crate::output::warn(&format!(
            "... and {} more (`kinodyn model --robot {spec}` lists them all)",
            warnings.len() - shown
        ));
    }
    if let Some(tool) = &args.tool {
        model = model.with_tool_frame(tool).with_context(|| "--tool")?;
    }
    if let Some(g) = &args.gravity {
        let g = kinodyn::io::parse_vec3(g, kinodyn::units::Dimension::Acceleration)
            .with_context(|| "--gravity")?;
        model = model.with_gravity(g).with_context(|| "--gravity")?;
    }
    Ok(model)
}

/// The folder of a model file given to `--robot` (mesh paths are relative
/// to it); `None` for a built-in name.
pub fn model_dir(spec: &str) -> Option<&std::path::Path> {
    let p = std::path::Path::new(spec);
    p.is_file().then(|| p.parent()).flatten()
}

/// Parses `--q` for `model`.
pub fn parse_q(model: &kinodyn::Model, text: &str) -> anyhow::Result<kinodyn::math::DVec> {
    kinodyn::io::parse_joint_vector(text, model).with_context(|| "--q")
}

/// `--q` parsed and checked: finite, and inside the position limits unless `--ignore-limits`.
pub fn joint_values(
    model: &kinodyn::Model,
    args: &crate::cli::JointArgs,
) -> anyhow::Result<kinodyn::math::DVec> {
    let q = parse_q(model, &args.q)?;
    if args.ignore_limits {
        model.check_q(q.as_slice())?
    } else {
        model.check_q_limits(q.as_slice())?
    }
    Ok(q)
}

/// A hint line for common errors, printed under the error.
pub fn hint(err: &anyhow::Error) -> Option<String> {
    match err.downcast_ref::<kinodyn::Error>()? {
        kinodyn::Error::JointCount {
            names,
            per_coordinate,
            ..
        } => Some(format!(
            "give one value per {}, in order: {names}",
            if *per_coordinate { "coordinate" } else { "joint" }
        )),
        kinodyn::Error::OutOfReach { .. } => Some("check the target's units (bare numbers are metres and radians)".into()),
        kinodyn::Error::IkNotConverged { .. } => {
            Some("try more starts (--restarts 32), an --initial guess, or a --mask for fewer pose components".into())
        }
        kinodyn::Error::NoSolutionWithinLimits { .. } => Some("--ignore-limits shows the solutions anyway".into()),
        kinodyn::Error::Io { cause, .. } if cause.kind() == std::io::ErrorKind::AlreadyExists => {
            Some("--force replaces it".into())
        }
        kinodyn::Error::UnreachablePathSample { .. } => Some(
            "the straight line leaves the workspace or the joint limits; without --cartesian the joints are interpolated"
                .into(),
        ),
        kinodyn::Error::JointLimit { .. } => {
            Some("`kinodyn model` shows the limits; --ignore-limits accepts the value anyway".into())
        }
        kinodyn::Error::StepTooSmall { .. } => Some(
            "loosen --rtol/--atol, simulate a shorter --duration, or use a fixed step (--integrator rk4 --dt 0.1ms)".into(),
        ),
        kinodyn::Error::Quantity { .. } => Some("values take units like 800mm, 0.8m, 90deg, 1.57rad; bare numbers are SI".into()),
        _ => None,
    }
}
