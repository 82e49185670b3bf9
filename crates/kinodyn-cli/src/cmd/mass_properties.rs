//! `kinodyn mass-properties`: volume, mass, centre of mass and inertia of a closed STL mesh.

use crate::cli::MassPropertiesArgs;
use crate::output::{print, print_json};
use anyhow::Context;
use kinodyn::units::{Dimension, parse};

pub fn run(args: &MassPropertiesArgs) -> anyhow::Result<()> {
    let density = parse(&args.density, Dimension::Density).context("--density")?;
    if density <= 0.0 {
        anyhow::bail!("--density must be positive, got {density} kg/m^3");
    }
    let scale = parse(&format!("1 {}", args.unit), Dimension::Length).context("--unit")?;
    let mesh = kinodyn::geometry::read_stl(&args.file, scale)?;
    let p = kinodyn::geometry::mass_properties(&mesh, density)
        .with_context(|| args.file.display().to_string())?;
    let rows: Vec<[f64; 3]> = (0..3)
        .map(|i| [p.inertia[(i, 0)], p.inertia[(i, 1)], p.inertia[(i, 2)]])
        .collect();
    if args.json {
        return print_json(&serde_json::json!({
            "volume": p.volume,
            "mass": p.mass,
            "com": [p.com.x, p.com.y, p.com.z],
            "inertia": rows,
        }));
    }
    let e = |v: f64| format!("{v:>13.6e}");
    let mut out = format!(
        "{}: {} triangles, density {} kg/m^3\n",
        args.file.display(),
        mesh.triangles.len(),
        density
    );
    out += &format!("volume          {} m^3\n", e(p.volume));
    out += &format!("mass            {} kg\n", e(p.mass));
    out += &format!(
        "centre of mass  {} {} {} m\n",
        e(p.com.x),
        e(p.com.y),
        e(p.com.z)
    );
    for (i, r) in rows.iter().enumerate() {
        let label = if i == 0 {
            "inertia (com)  "
        } else {
            "               "
        };
        let unit = if i == 0 { " kg m^2" } else { "" };
        out += &format!("{label} {} {} {}{unit}\n", e(r[0]), e(r[1]), e(r[2]));
    }
    print(&out)
}
