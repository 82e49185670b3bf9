//! `kinodyn convert IN OUT`: a robot from any source written as TOML or URDF.

use super::load_robot_spec;
use crate::cli::ConvertArgs;
use crate::output::print;

pub fn run(args: &ConvertArgs) -> anyhow::Result<()> {
    let ext = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let format = match ext.as_deref() {
        Some("toml") => "TOML model file",
        Some("urdf") => "URDF",
        _ => anyhow::bail!(
            "{}: unknown output format (the extension must be .toml or .urdf)",
            args.output.display()
        ),
    };
    let model = load_robot_spec(&args.input, &args.opts)?;
    if format == "URDF" {
        kinodyn::io::urdf::write_urdf_file(&model, &args.output, args.force)?;
    } else {
        kinodyn::io::write_model_file(&model, &args.output, args.force)?;
    }
    print(&format!(
        "wrote {} ({} joints) as a {format} to {}\n",
        model.name(),
        model.n_joints(),
        args.output.display()
    ))
}
