//! Hot kernels do not allocate: a counting global allocator over one call of
//! each after `Data::new` (its own test binary, since the allocator is global).
#![allow(clippy::unwrap_used, clippy::expect_used)]
// The counting allocator is the only unsafe code in the project (a test).
#![allow(unsafe_code)]

use kinodyn::dynamics::{
    aba, crba, forward_dynamics_cholesky, gravity_torques, kinetic_energy, lagrange,
    nonlinear_effects, potential_energy, rnea,
};
use kinodyn::kinematics::{fk, link_jacobian, task_jacobian, tool_jacobian};
use kinodyn::{Data, ReferenceFrame};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator and only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A named kernel run against one `Data`.
type Kernel<'a> = (&'static str, Box<dyn Fn(&mut Data) + 'a>);

/// The fewest allocations over five runs of `f`: the test harness's own
/// threads may allocate while one run counts; a real allocation shows every time.
fn count_min(mut f: impl FnMut()) -> usize {
    (0..5).map(|_| count(&mut f)).min().unwrap_or(0)
}

fn count(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    f();
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

/// The same generic state formula as the kernels bench.
fn state(n: usize, k: f64) -> Vec<f64> {
    (0..n)
        .map(|i| 0.1 + 0.37 * k * ((i as f64 + 1.0) * 0.7).sin())
        .collect()
}

#[test]
fn kernels_do_not_allocate() {
    // the counter sees allocations (so a zero below means something)
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
    for name in ["scara", "ur5", "panda"] {
        kernels_do_not_allocate_on(name);
    }
    general_kernels_do_not_allocate();
    trajectory_evaluation_does_not_allocate();
    batch_lane_kernels_do_not_allocate();
    simulation_steps_and_controllers_do_not_allocate();
}

fn kernels_do_not_allocate_on(name: &str) {
    let model = kinodyn::library::builtin(name).unwrap();
    let n = model.dof();
    let mut d = Data::new(&model);
    let (q, qd, qdd, tau) = (state(n, 1.0), state(n, 2.0), state(n, 3.0), state(n, -1.5));
    let mut kernels: Vec<Kernel> = vec![
        (
            "fk",
            Box::new(|d| {
                fk(&model, d, &q);
            }),
        ),
        (
            "tool_jacobian (world)",
            Box::new(|d| {
                tool_jacobian(&model, d, &q, ReferenceFrame::World);
            }),
        ),
        (
            "tool_jacobian (local)",
            Box::new(|d| {
                tool_jacobian(&model, d, &q, ReferenceFrame::Local);
            }),
        ),
        (
            "link_jacobian",
            Box::new(|d| {
                link_jacobian(&model, d, &q, n / 2, ReferenceFrame::World);
            }),
        ),
        (
            "rnea",
            Box::new(|d| {
                rnea(&model, d, &q, &qd, &qdd);
            }),
        ),
        (
            "gravity_torques",
            Box::new(|d| {
                gravity_torques(&model, d, &q);
            }),
        ),
        (
            "nonlinear_effects",
            Box::new(|d| {
                nonlinear_effects(&model, d, &q, &qd);
            }),
        ),
        (
            "crba",
            Box::new(|d| {
                crba(&model, d, &q);
            }),
        ),
        (
            "aba",
            Box::new(|d| {
                aba(&model, d, &q, &qd, &tau);
            }),
        ),
        (
            "forward_dynamics_cholesky",
            Box::new(|d| {
                forward_dynamics_cholesky(&model, d, &q, &qd, &tau);
            }),
        ),
        (
            "lagrange::mass_matrix",
            Box::new(|d| {
                lagrange::mass_matrix(&model, d, &q);
            }),
        ),
        (
            "lagrange::coriolis_matrix",
            Box::new(|d| {
                lagrange::coriolis_matrix(&model, d, &q, &qd);
            }),
        ),
        (
            "lagrange::gravity_vector",
            Box::new(|d| {
                lagrange::gravity_vector(&model, d, &q);
            }),
        ),
        (
            "lagrange::inverse_dynamics",
            Box::new(|d| {
                lagrange::inverse_dynamics(&model, d, &q, &qd, &qdd);
            }),
        ),
        (
            "lagrange::inverse_dynamics_christoffel",
            Box::new(|d| {
                lagrange::inverse_dynamics_christoffel(&model, d, &q, &qd, &qdd);
            }),
        ),
        (
            "kinetic_energy",
            Box::new(|d| {
                kinetic_energy(&model, d, &q, &qd);
            }),
        ),
        (
            "potential_energy",
            Box::new(|d| {
                potential_energy(&model, d, &q);
            }),
        ),
    ];
    if model.task_space().is_some() {
        kernels.push((
            "task_jacobian",
            Box::new(|d| {
                task_jacobian(&model, d, &q).unwrap();
            }),
        ));
    }
    for (kernel, k) in &kernels {
        k(&mut d); // warm-up
        let a = count(|| k(&mut d));
        assert_eq!(a, 0, "{name}: {kernel} allocated {a} times");
    }
}

/// A floating base with a ball joint, a universal and a helical joint, and a
/// mimic joint: the algorithms over every joint type.
const MIXED: &str = r#"
name = "mixed"
[[joints]]
name = "base"
type = "free_flyer"
inertial = { mass = 5, com = [0, 0, 0], inertia = { xx = 0.1, yy = 0.1, zz = 0.1 } }
[[joints]]
name = "ball"
type = "spherical"
parent = "base"
origin = { xyz = [0, 0, 0.1] }
inertial = { mass = 1, com = [0, 0, 0.1], inertia = { xx = 0.01, yy = 0.01, zz = 0.005 } }
[[joints]]
name = "cardan"
type = "universal"
parent = "ball"
origin = { xyz = [0, 0, 0.2] }
axis = [1, 0, 0]
axis2 = [0, 1, 0]
inertial = { mass = 1, com = [0, 0, 0.1], inertia = { xx = 0.01, yy = 0.01, zz = 0.005 } }
[[joints]]
name = "screw"
type = "helical"
parent = "cardan"
origin = { xyz = [0, 0, 0.2] }
axis = [0, 0, 1]
pitch = 0.01
inertial = { mass = 0.5, com = [0, 0, 0.05], inertia = { xx = 0.001, yy = 0.001, zz = 0.001 } }
[[joints]]
name = "f1"
type = "prismatic"
parent = "screw"
axis = [0, 1, 0]
inertial = { mass = 0.1, com = [0, 0, 0], inertia = { xx = 1e-4, yy = 1e-4, zz = 1e-4 } }
[[joints]]
name = "f2"
type = "prismatic"
parent = "screw"
axis = [0, -1, 0]
mimic = { joint = "f1" }
inertial = { mass = 0.1, com = [0, 0, 0], inertia = { xx = 1e-4, yy = 1e-4, zz = 1e-4 } }
"#;

fn general_kernels_do_not_allocate() {
    let with_mimic = kinodyn::io::parse_model_str(MIXED, "mixed.toml").unwrap();
    let cut = MIXED.split("[[joints]]\nname = \"f2\"").next().unwrap();
    let without = kinodyn::io::parse_model_str(cut, "mixed.toml").unwrap();
    for model in [&with_mimic, &without] {
        assert!(model.uses_general_algorithms());
        let nv = model.nv();
        let mut d = Data::new(model);
        let mut q = model.neutral_q();
        let v = state(nv, 0.5);
        model.integrate_into(model.neutral_q().as_slice(), &v, 1.0, q.as_mut_slice());
        let q = q.as_slice().to_vec();
        let (qd, qdd, tau) = (state(nv, 1.0), state(nv, 2.0), state(nv, -1.5));
        let mut out = vec![0.0; model.nq()];
        let kernels: Vec<Kernel> = vec![
            (
                "fk",
                Box::new(|d| {
                    let _ = fk(model, d, &q);
                }),
            ),
            (
                "tool_jacobian",
                Box::new(|d| {
                    let _ = tool_jacobian(model, d, &q, ReferenceFrame::World);
                }),
            ),
            (
                "rnea",
                Box::new(|d| {
                    let _ = rnea(model, d, &q, &qd, &qdd);
                }),
            ),
            (
                "crba",
                Box::new(|d| {
                    let _ = crba(model, d, &q);
                }),
            ),
            (
                "aba",
                Box::new(|d| {
                    let _ = aba(model, d, &q, &qd, &tau);
                }),
            ),
            (
                "kinetic_energy",
                Box::new(|d| {
                    let _ = kinetic_energy(model, d, &q, &qd);
                }),
            ),
        ];
        for (kernel, k) in &kernels {
            k(&mut d);
            let a = count(|| k(&mut d));
            assert_eq!(a, 0, "{}: {kernel} allocated {a} times", model.nq());
        }
        let a = count(|| model.integrate_into(&q, &qd, 0.01, &mut out));
        assert_eq!(a, 0, "integrate_into allocated {a} times");
    }
}

/// Evaluating a trajectory point into a preallocated buffer, and resampling
/// into a preallocated `SampledTrajectory`, allocate nothing.
fn trajectory_evaluation_does_not_allocate() {
    use kinodyn::trajectory::{
        JointTrajectory, PolynomialProfile, PolynomialTrajectory, SampledTrajectory,
        TrajectoryPoint, sample, sample_into,
    };
    let tr = PolynomialTrajectory::new(
        PolynomialProfile::Septic4567,
        &[0.0, 0.0, 0.0, 0.0],
        &[0.8, 0.5, 1.2, 0.1],
        1.0,
    )
    .unwrap();
    let sampled = sample(&tr, 101).unwrap();
    let mut p = TrajectoryPoint::zeros(4);
    let mut buf = SampledTrajectory::zeros(4, 101);
    tr.eval(0.3, &mut p);
    let a = count_min(|| tr.eval(0.37, &mut p));
    assert_eq!(a, 0, "PolynomialTrajectory::eval allocated {a} times");
    let a = count_min(|| sampled.eval(0.37, &mut p));
    assert_eq!(a, 0, "SampledTrajectory::eval allocated {a} times");
    let a = count_min(|| sampled.point(17, &mut p));
    assert_eq!(a, 0, "SampledTrajectory::point allocated {a} times");
    let a = count_min(|| sample_into(&tr, &mut buf).unwrap());
    assert_eq!(a, 0, "sample_into allocated {a} times");
}

/// Run from the one `#[test]` of this binary: a second test would run in
/// parallel and its allocations would be counted too.
fn simulation_steps_and_controllers_do_not_allocate() {
    use kinodyn::simulation::{
        ComputedTorque, Controller, FeedForward, Integrator, Outputs, RobotSystem, SimOptions,
        ZeroTorque, simulate,
    };
    use kinodyn::trajectory::{JointTrajectory, TrajectoryPoint};
    struct Hold(Vec<f64>);
    impl JointTrajectory for Hold {
        fn dof(&self) -> usize {
            self.0.len()
        }
        fn duration(&self) -> f64 {
            1.0
        }
        fn eval(&self, _t: f64, out: &mut TrajectoryPoint) {
            out.q.as_mut_slice().copy_from_slice(&self.0);
            out.qd.fill(0.0);
            out.qdd.fill(0.0);
            out.jerk.fill(0.0);
        }
    }
    let model = kinodyn::library::scara();
    let reference = Hold(vec![0.3, 0.4, -0.2, 0.05]);
    let mut sys = RobotSystem::new(&model).unwrap();
    let (q, qd) = ([0.3, 0.4, -0.2, 0.05], [0.1, -0.5, 0.2, 0.3]);
    let mut tau = [0.0; 4];
    let mut ct = ComputedTorque::critically_damped(&reference, 10.0).unwrap();
    let mut ff = FeedForward::new(&reference);
    for c in [&mut ct as &mut dyn Controller, &mut ff, &mut ZeroTorque] {
        let n = count_min(|| c.torque(&mut sys, 0.5, &q, &qd, &mut tau).unwrap());
        assert_eq!(n, 0, "a controller allocated");
    }
    // Whole runs: the allocation count does not grow with the number of steps
    // (hard stops on: the quill hits its limit and is held).
    let run = |t_end: f64| {
        let o = SimOptions {
            outputs: Outputs::Count(11),
            ..SimOptions::new(Integrator::dormand_prince(1e-10, 1e-10), t_end)
        };
        count_min(|| {
            simulate(&model, &mut ZeroTorque, &[0.0; 4], &[0.0; 4], &o).unwrap();
        })
    };
    let rk4 = |dt: f64| {
        let o = SimOptions {
            outputs: Outputs::Count(11),
            ..SimOptions::new(Integrator::Rk4 { dt }, 0.5)
        };
        count_min(|| {
            simulate(&model, &mut ZeroTorque, &[0.0; 4], &[0.0; 4], &o).unwrap();
        })
    };
    let (coarse, fine) = (rk4(1e-3), rk4(1e-4));
    assert_eq!(
        coarse, fine,
        "RK4: 500 steps allocate {coarse}, 5000 steps {fine}"
    );
    let (short, long) = (run(0.1), run(1.0));
    assert_eq!(
        short + 1,
        long,
        "allocations {short} (0.1 s) vs {long} (1 s, one stop event)"
    );
}

/// The batch lane kernels on the calling thread (`rnea_batch_with`), with
/// a workspace made once, allocate nothing: joint-major and state-major,
/// a whole number of lane groups and not.
fn batch_lane_kernels_do_not_allocate() {
    use kinodyn::batch::{
        LaneWorkspace, States, StatesMut, aba_batch_with, fk_batch_with, rnea_batch_with,
    };
    for name in ["scara", "ur5", "panda"] {
        let model = kinodyn::library::builtin(name).unwrap();
        let n = model.dof();
        let mut ws = LaneWorkspace::new(&model);
        for len in [64, 37] {
            let x: Vec<f64> = (0..n * len).map(|k| (k as f64 * 0.37).sin()).collect();
            let mut tau = vec![0.0; n * len];
            for make in [States::joint_major, States::state_major] {
                let mut run = || {
                    let out = if make(&x, n).layout() == kinodyn::batch::Layout::JointMajor {
                        StatesMut::joint_major(&mut tau, n)
                    } else {
                        StatesMut::state_major(&mut tau, n)
                    };
                    rnea_batch_with(&model, &mut ws, make(&x, n), make(&x, n), make(&x, n), out)
                        .unwrap();
                };
                run();
                let a = count_min(&mut run);
                assert_eq!(
                    a, 0,
                    "{name}: rnea_batch_with ({len} states) allocated {a} times"
                );
                let mut run = || {
                    let out = StatesMut::new(&mut tau, n, make(&x, n).layout());
                    aba_batch_with(&model, &mut ws, make(&x, n), make(&x, n), make(&x, n), out)
                        .unwrap();
                };
                run();
                let a = count_min(&mut run);
                assert_eq!(
                    a, 0,
                    "{name}: aba_batch_with ({len} states) allocated {a} times"
                );
                let mut poses = vec![kinodyn::Se3::identity(); len];
                let mut run = || fk_batch_with(&model, &mut ws, make(&x, n), &mut poses).unwrap();
                run();
                let a = count_min(&mut run);
                assert_eq!(
                    a, 0,
                    "{name}: fk_batch_with ({len} states) allocated {a} times"
                );
            }
        }
    }
}
