//! `rnea_batch` over the case study's 100001 SCARA samples on a 1-thread
//! and a 2-thread rayon pool: the throughput of each and their ratio
//! (printed first, from the median of 15 runs each, then criterion's
//! figures). `cargo bench -p kinodyn --bench batch`
//!
//! Also printed first: on the calling thread alone, the scalar per-sample
//! loop (gather a state, `rnea`, scatter: the baseline) against the
//! lane kernel (`rnea_batch_with`), interleaved, as wall time and as this
//! thread's CPU time (from `/proc/thread-self/schedstat`, which a loaded
//! machine inflates much less than the wall clock).
#![allow(clippy::expect_used, clippy::print_stdout)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use kinodyn::batch::{
    LaneWorkspace, States, StatesMut, aba_batch_with, fk_batch, fk_batch_with, rnea_batch,
    rnea_batch_with, trajectory_states,
};
use kinodyn::study::{StudySpec, reference_trajectory};
use kinodyn::trajectory::{SampledTrajectory, sample};
use std::hint::black_box;
use std::time::Instant;

fn study_samples() -> SampledTrajectory {
    let spec = StudySpec::report();
    sample(&reference_trajectory(&spec).expect("valid"), spec.samples).expect("valid")
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
}

fn run(model: &kinodyn::Model, traj: &SampledTrajectory, tau: &mut [f64]) {
    let [q, qd, qdd] = trajectory_states(traj);
    rnea_batch(model, q, qd, qdd, StatesMut::joint_major(tau, 4)).expect("sizes match");
    black_box(&tau);
}

/// Median wall time of `runs` batches on `pool`, s.
fn median_time(
    pool: &rayon::ThreadPool,
    model: &kinodyn::Model,
    traj: &SampledTrajectory,
    runs: usize,
) -> (f64, f64) {
    let mut tau = vec![0.0; 4 * traj.len()];
    pool.install(|| run(model, traj, &mut tau)); // warm-up
    let mut t: Vec<(f64, f64)> = (0..runs)
        .map(|_| {
            let (c, s) = (process_cpu(), Instant::now());
            pool.install(|| run(model, traj, &mut tau));
            (s.elapsed().as_secs_f64(), process_cpu() - c)
        })
        .collect();
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    t[runs / 2]
}

/// CPU time of all this process's threads so far, s (Linux; NaN elsewhere).
fn process_cpu() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return f64::NAN;
    };
    tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .sum::<f64>()
        * 1e-9
}

/// Wall time of `copies` plain RNEA loops over all samples, each on its own thread, s.
fn plain_loops(model: &kinodyn::Model, traj: &SampledTrajectory, copies: usize) -> f64 {
    let s = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..copies {
            scope.spawn(|| {
                let mut d = kinodyn::Data::new(model);
                let mut p = kinodyn::trajectory::TrajectoryPoint::zeros(4);
                let mut acc = 0.0;
                for k in 0..traj.len() {
                    traj.point(k, &mut p);
                    acc += kinodyn::dynamics::rnea(
                        model,
                        &mut d,
                        p.q.as_slice(),
                        p.qd.as_slice(),
                        p.qdd.as_slice(),
                    )[0];
                }
                black_box(acc)
            });
        }
    });
    s.elapsed().as_secs_f64()
}

/// This thread's CPU time so far, s (Linux; `None` elsewhere).
fn thread_cpu() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// `(wall, cpu)` seconds of `f`.
fn timed(f: &mut dyn FnMut()) -> (f64, f64) {
    let (c0, s) = (thread_cpu(), Instant::now());
    f();
    let wall = s.elapsed().as_secs_f64();
    let cpu = match (c0, thread_cpu()) {
        (Some(a), Some(b)) => b - a,
        _ => f64::NAN,
    };
    (wall, cpu)
}

/// The scalar loop over the joint-major columns, the baseline of the lane
/// kernel: gather one state, `rnea`, scatter tau.
fn scalar_columns(model: &kinodyn::Model, traj: &SampledTrajectory, tau: &mut [f64]) {
    let [q, qd, qdd] = trajectory_states(traj);
    let (n, len) = (4, traj.len());
    let mut d = kinodyn::Data::new(model);
    let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..len {
        q.get(k, &mut a);
        qd.get(k, &mut b);
        qdd.get(k, &mut c);
        let t = kinodyn::dynamics::rnea(model, &mut d, &a, &b, &c);
        for i in 0..n {
            tau[i * len + k] = t[i];
        }
    }
    black_box(&tau);
}

/// The lane kernel on the calling thread.
fn lanes_columns(
    model: &kinodyn::Model,
    ws: &mut LaneWorkspace,
    [q, qd, qdd]: [States<'_>; 3],
    tau: &mut [f64],
) {
    rnea_batch_with(model, ws, q, qd, qdd, StatesMut::joint_major(tau, 4)).expect("sizes match");
    black_box(&tau);
}

/// Scalar loop vs lane kernel on this thread, interleaved; prints the best
/// wall and CPU time of `rounds` runs each.
fn same_thread(model: &kinodyn::Model, traj: &SampledTrajectory, rounds: usize) {
    let len = traj.len();
    let mut tau = vec![0.0; 4 * len];
    let mut ws = LaneWorkspace::new(model);
    let states = trajectory_states(traj);
    let (mut s, mut l) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        s.push(timed(&mut || scalar_columns(model, traj, &mut tau)));
        l.push(timed(&mut || {
            lanes_columns(model, &mut ws, states, &mut tau)
        }));
    }
    let best = |v: &[(f64, f64)], cpu: bool| {
        v.iter()
            .map(|t| if cpu { t.1 } else { t.0 })
            .fold(f64::INFINITY, f64::min)
    };
    for (name, v) in [("scalar loop", &s), ("lane kernel", &l)] {
        println!(
            "{name}, {len} SCARA samples, this thread: wall {:.2} ms ({:.0} ns/sample), cpu {:.2} ms ({:.0} ns/sample) (best of {rounds})",
            best(v, false) * 1e3,
            best(v, false) * 1e9 / len as f64,
            best(v, true) * 1e3,
            best(v, true) * 1e9 / len as f64,
        );
    }
    println!(
        "lane kernel speedup on one thread: wall {:.2}x, cpu {:.2}x",
        best(&s, false) / best(&l, false),
        best(&s, true) / best(&l, true)
    );
    // forward dynamics at the RNEA torques, the same way
    let tau_in = tau.clone();
    let mut qdd = vec![0.0; 4 * len];
    let (mut s, mut l) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        s.push(timed(&mut || {
            let mut d = kinodyn::Data::new(model);
            let t = States::joint_major(&tau_in, 4);
            let (mut a, mut b, mut c) = (vec![0.0; 4], vec![0.0; 4], vec![0.0; 4]);
            for k in 0..len {
                states[0].get(k, &mut a);
                states[1].get(k, &mut b);
                t.get(k, &mut c);
                let r = kinodyn::dynamics::aba(model, &mut d, &a, &b, &c);
                for i in 0..4 {
                    qdd[i * len + k] = r[i];
                }
            }
            black_box(&qdd);
        }));
        l.push(timed(&mut || {
            let t = States::joint_major(&tau_in, 4);
            let out = StatesMut::joint_major(&mut qdd, 4);
            aba_batch_with(model, &mut ws, states[0], states[1], t, out).expect("sizes match");
            black_box(&qdd);
        }));
    }
    println!(
        "aba, {len} SCARA samples, this thread: scalar loop cpu {:.2} ms ({:.0} ns/sample), lane kernel cpu {:.2} ms \
         ({:.0} ns/sample); speedup wall {:.2}x, cpu {:.2}x",
        best(&s, true) * 1e3,
        best(&s, true) * 1e9 / len as f64,
        best(&l, true) * 1e3,
        best(&l, true) * 1e9 / len as f64,
        best(&s, false) / best(&l, false),
        best(&s, true) / best(&l, true)
    );
    // forward kinematics (the tool pose) the same way
    let mut poses = vec![kinodyn::Se3::identity(); len];
    let (mut s, mut l) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        s.push(timed(&mut || {
            let mut d = kinodyn::Data::new(model);
            let mut a = vec![0.0; 4];
            for (k, p) in poses.iter_mut().enumerate() {
                states[0].get(k, &mut a);
                *p = *kinodyn::kinematics::fk(model, &mut d, &a);
            }
            black_box(&poses);
        }));
        l.push(timed(&mut || {
            fk_batch_with(model, &mut ws, states[0], &mut poses).expect("sizes match");
            black_box(&poses);
        }));
    }
    println!(
        "fk, {len} SCARA samples, this thread: scalar loop cpu {:.2} ms ({:.0} ns/sample), lane kernel cpu {:.2} ms \
         ({:.0} ns/sample); speedup wall {:.2}x, cpu {:.2}x",
        best(&s, true) * 1e3,
        best(&s, true) * 1e9 / len as f64,
        best(&l, true) * 1e3,
        best(&l, true) * 1e9 / len as f64,
        best(&s, false) / best(&l, false),
        best(&s, true) / best(&l, true)
    );
}

fn batch(c: &mut Criterion) {
    let model = kinodyn::library::scara();
    let traj = study_samples();
    let len = traj.len();
    same_thread(&model, &traj, 15);
    let (p1, p2) = (pool(1), pool(2));
    // interleaved rounds, so a load change on the machine hits both alike
    let (mut t1, mut t2) = (Vec::new(), Vec::new());
    for _ in 0..5 {
        t1.push(median_time(&p1, &model, &traj, 15));
        t2.push(median_time(&p2, &model, &traj, 15));
    }
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let wall = |v: &[(f64, f64)]| v.iter().map(|t| t.0).fold(f64::INFINITY, f64::min);
    let cpu = |v: &[(f64, f64)]| v.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
    let (a, b) = (wall(&t1), wall(&t2));
    println!(
        "rnea_batch, {len} SCARA samples: 1 thread {:.2} ms ({:.1} Msamples/s, {:.0} ns/sample), \
         2 threads {:.2} ms ({:.1} Msamples/s); speedup {:.2}x (best of 5 rounds of the median of 15; \
         {} cores available)",
        a * 1e3,
        len as f64 / a * 1e-6,
        a * 1e9 / len as f64,
        b * 1e3,
        len as f64 / b * 1e-6,
        a / b,
        std::thread::available_parallelism().map_or(0, |n| n.get()),
    );
    println!(
        "rnea_batch CPU time of all threads per batch (best round): 1 thread {:.2} ms, 2 threads {:.2} ms \
         (2 x wall of an ideal 2-thread run; more means parallel overhead or waiting that spins)",
        cpu(&t1) * 1e3,
        cpu(&t2) * 1e3
    );
    // what the machine gives two threads at all: the plain per-sample loop
    // run alone, then on two std threads at once (no rayon)
    let (mut l1, mut l2) = (Vec::new(), Vec::new());
    for _ in 0..5 {
        l1.push(plain_loops(&model, &traj, 1));
        l2.push(plain_loops(&model, &traj, 2));
    }
    println!(
        "control: the plain loop over the samples alone {:.2} ms, two copies on two threads at once {:.2} ms \
         (machine's two-thread throughput ratio {:.2}x)",
        best(&l1) * 1e3,
        best(&l2) * 1e3,
        2.0 * best(&l1) / best(&l2)
    );
    let mut g = c.benchmark_group("rnea_batch_100001");
    g.sample_size(30);
    g.throughput(Throughput::Elements(len as u64));
    let mut tau = vec![0.0; 4 * len];
    for (threads, p) in [(1, &p1), (2, &p2)] {
        g.bench_function(format!("{threads}_thread"), |bch| {
            bch.iter(|| p.install(|| run(&model, &traj, &mut tau)))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("rnea_100001_this_thread");
    g.sample_size(20);
    g.throughput(Throughput::Elements(len as u64));
    g.bench_function("scalar_loop", |bch| {
        bch.iter(|| scalar_columns(&model, &traj, &mut tau))
    });
    let mut ws = LaneWorkspace::new(&model);
    let states = trajectory_states(&traj);
    g.bench_function("lane_kernel", |bch| {
        bch.iter(|| lanes_columns(&model, &mut ws, states, &mut tau))
    });
    g.finish();
    let mut g = c.benchmark_group("fk_batch_100001");
    g.sample_size(20);
    g.throughput(Throughput::Elements(len as u64));
    let mut poses = vec![kinodyn::Se3::identity(); len];
    for (threads, p) in [(1, &p1), (2, &p2)] {
        g.bench_function(format!("{threads}_thread"), |bch| {
            bch.iter(|| p.install(|| fk_batch(&model, states[0], &mut poses).expect("sizes match")))
        });
    }
    g.finish();
}

criterion_group!(benches, batch);
criterion_main!(benches);
