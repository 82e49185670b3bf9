//! `kinodyn bench`: the time per call of each kernel on a robot.

use super::load_robot;
use super::progress_bar;
use crate::bench::{BenchOptions, Kernel, time_kernels};
use crate::cli::BenchArgs;
use crate::output::{Table, num, print};
use serde_json::{Value, json};

pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let model = load_robot(&args.robot)?;
    model.require_simple_joints("kinodyn bench")?;
    if !(1..=100_000).contains(&args.batches) {
        anyhow::bail!(
            "--batches must be between 1 and 100000, got {}",
            args.batches
        );
    }
    let options = BenchOptions {
        batches: args.batches as usize,
        seed: args.seed,
        ..BenchOptions::default()
    };
    let bar = progress_bar();
    let kernels = Kernel::ALL.len() as f64;
    let mut on_progress = |kernel: Kernel, done: usize, total: usize| {
        let k = Kernel::ALL.iter().position(|x| *x == kernel).unwrap_or(0) as f64;
        bar.set_message(kernel.name());
        bar.set_position((1000.0 * (k + done as f64 / total as f64) / kernels) as u64);
    };
    let timings = time_kernels(&model, &options, &mut on_progress)?;
    bar.finish_and_clear();
    let dof = model.dof();
    if args.json {
        // keys in this order: robot, dof, then the kernels as `kinodyn bench` lists them
        let mut fields = vec![
            ("robot".to_string(), json!(model.name())),
            ("dof".to_string(), json!(dof)),
        ];
        for t in &timings.kernels {
            fields.push((t.kernel.name().to_string(), json!(t.ns_per_call)));
        }
        let body: Vec<String> = fields
            .iter()
            .map(|(k, v)| format!("  {}: {v}", Value::from(k.as_str())))
            .collect();
        return print(&format!("{{\n{}\n}}\n", body.join(",\n")));
    }
    let mut s = format!(
        "{}: {dof} joints; median of {} batches per kernel, single thread, random states of seed {}\n\n",
        model.name(),
        options.batches,
        options.seed
    );
    let mut t = Table::new(["algorithm", "ns/call", "ns/joint", "fastest", "slowest"]);
    for k in &timings.kernels {
        t.row([
            k.kernel.name().to_string(),
            num(k.ns_per_call, 1),
            num(k.ns_per_call / dof.max(1) as f64, 1),
            num(k.min_ns, 1),
            num(k.max_ns, 1),
        ]);
    }
    s += &t.render();
    s += "\nns/call: the median batch; fastest, slowest: the extreme batches (ns per call)\n";
    print(&s)
}
