//! Hot kernels do not allocate: a counting global allocator over one call of
//! each after `Data::new` (its own test binary, since the allocator is global).
#![allow(clippy::unwrap_used, clippy::expect_used)]
// The counting allocator is the only unsafe code in the project (a test).
#![allow(unsafe_code)]

use kinodyn::dynamics::{
    aba, crba, forward_dynamics_cholesky, gravity_torques, kinetic_energy, lagrange,
    potential_energy, rnea,
};
use kinodyn::kinematics::{fk, task_jacobian, tool_jacobian};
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

#[test]
fn kernels_do_not_allocate() {
    let model = kinodyn::model::library::scara();
    let mut d = Data::new(&model);
    let q = [0.3, 0.4, -0.2, 0.05];
    let qd = [0.1, -0.5, 0.2, 0.3];
    let qdd = [0.2, 1.5, -0.3, 0.1];
    let tau = [1.0, 0.5, -0.2, -1.0];
    let kernels: Vec<Kernel> = vec![
        (
            "fk",
            Box::new(|d| {
                fk(&model, d, &q);
            }),
        ),
        (
            "tool_jacobian",
            Box::new(|d| {
                tool_jacobian(&model, d, &q, ReferenceFrame::World);
            }),
        ),
        (
            "task_jacobian",
            Box::new(|d| {
                task_jacobian(&model, d, &q).unwrap();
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
            "lagrange::inverse_dynamics",
            Box::new(|d| {
                lagrange::inverse_dynamics(&model, d, &q, &qd, &qdd);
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
    // the counter sees allocations (so a zero below means something)
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
    for (name, k) in &kernels {
        k(&mut d); // warm-up
        let n = count(|| k(&mut d));
        assert_eq!(n, 0, "{name} allocated {n} times");
    }
    simulation_steps_and_controllers_do_not_allocate();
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
    let model = kinodyn::model::library::scara();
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
