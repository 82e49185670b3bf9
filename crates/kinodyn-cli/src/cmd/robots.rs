//! `kinodyn robots`: the built-in models.

use crate::cli::RobotsArgs;
use crate::output::{Table, print, print_json};
use kinodyn::model::library::BUILTINS;

pub fn run(args: &RobotsArgs) -> anyhow::Result<()> {
    let rows: Vec<_> = BUILTINS
        .iter()
        .map(|b| {
            let m = (b.build)();
            let conv = m.dh_table().map_or("tree", |t| t.convention.as_str());
            (b.name, m.dof(), conv, b.summary, m.source().to_string())
        })
        .collect();
    if args.json {
        let v: Vec<_> = rows
            .iter()
            .map(|(n, dof, conv, s, src)| serde_json::json!({"name": n, "dof": dof, "convention": conv, "summary": s, "source": src}))
            .collect();
        return print_json(&serde_json::Value::from(v));
    }
    let mut t = Table::new(["name", "dof", "convention", "description"]);
    for (n, dof, conv, s, _) in &rows {
        t.row([
            n.to_string(),
            dof.to_string(),
            conv.to_string(),
            s.to_string(),
        ]);
    }
    print(
        &(t.render()
            + "\nUse one with --robot NAME, or give a model file: --robot path/to/robot.toml\n"),
    )
}
