//! `kinodyn robots`: the built-in models.

use crate::cli::RobotsArgs;
use crate::output::{Table, print, print_json};
use kinodyn::library::BUILTINS;

/// One row of the listing.
struct Row {
    name: &'static str,
    dof: usize,
    /// `R`/`P` per joint, base to tip (`PRRP`, `RRRRRR`).
    joints: String,
    /// `standard`, `modified` or `tree`.
    convention: &'static str,
    summary: &'static str,
    source_short: &'static str,
    source: String,
}

pub fn run(args: &RobotsArgs) -> anyhow::Result<()> {
    let rows: Vec<Row> = BUILTINS
        .iter()
        .map(|b| {
            let m = (b.build)();
            Row {
                name: b.name,
                dof: m.dof(),
                joints: m.joints().iter().map(|j| j.kind.letter()).collect(),
                convention: m.dh_table().map_or("tree", |t| t.convention.as_str()),
                summary: b.summary,
                source_short: b.source_short,
                source: m.source().to_string(),
            }
        })
        .collect();
    if args.json {
        let v: Vec<_> = rows
            .iter()
            .map(|r| {
                serde_json::json!({
                    "name": r.name,
                    "dof": r.dof,
                    "joints": r.joints,
                    "convention": r.convention,
                    "summary": r.summary,
                    "source_short": r.source_short,
                    "source": r.source,
                })
            })
            .collect();
        return print_json(&serde_json::Value::from(v));
    }
    let mut t = Table::new([
        "name",
        "dof",
        "joints",
        "convention",
        "description",
        "source",
    ]);
    for r in &rows {
        t.row([
            r.name.to_string(),
            r.dof.to_string(),
            r.joints.clone(),
            r.convention.to_string(),
            r.summary.to_string(),
            r.source_short.to_string(),
        ]);
    }
    print(
        &(t.render()
            + "\nUse one with --robot NAME, or give a model file: --robot path/to/robot.toml\n\
               `kinodyn model --robot NAME` shows a model and its full source.\n"),
    )
}
