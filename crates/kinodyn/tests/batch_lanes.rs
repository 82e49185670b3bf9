//! The SIMD lane kernels of `rnea_batch` and `fk_batch` equal the scalar
//! `rnea` and `fk` bit for bit (and `aba_batch`, one scalar call per state,
//! equals `aba`):
//! random D-H robots of both conventions (1-8 joints, prismatic joints,
//! drives with friction and rotor inertia), trees with general axes, state
//! counts that are not a multiple of the lane count, both layouts, the
//! sequential and the parallel path, and awkward values (signed zeros, exact
//! quadrant angles, zero rates at which Coulomb friction switches).

use crate::batch::{Kernel3, arrange, bits, reference};
use crate::support::{random_dh_robot, random_full_dh_robot, random_q, random_tree_robot, rng};
use kinodyn::batch::{
    LANES, LaneWorkspace, Layout, PARALLEL_MIN, States, StatesMut, aba_batch, aba_batch_with,
    fk_batch, fk_batch_with, rnea_batch, rnea_batch_with,
};
use kinodyn::dynamics::{aba, rnea};
use kinodyn::kinematics::fk;
use kinodyn::model::DhConvention;
use kinodyn::{Data, Model, Se3};
use rand::Rng;
use std::f64::consts::{FRAC_PI_2, PI};

/// `len` random states, state-major; about one value in six is special.
fn states(model: &Model, len: usize, seed: u64) -> [Vec<f64>; 3] {
    let mut r = rng(seed);
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    for _ in 0..len {
        let q = random_q(&mut r, model);
        for qi in q {
            let special = [0.0, -0.0, FRAC_PI_2, -FRAC_PI_2, PI, 0.25];
            let pick = |x: f64, r: &mut rand_chacha::ChaCha8Rng| {
                if r.random_bool(1.0 / 6.0) {
                    special[r.random_range(0..special.len())]
                } else {
                    x
                }
            };
            let v = pick(qi, &mut r);
            out[0].push(v);
            let v = r.random_range(-3.0..3.0);
            let v = pick(v, &mut r);
            out[1].push(v);
            let v = r.random_range(-3.0..3.0);
            let v = pick(v, &mut r);
            out[2].push(v);
        }
    }
    out
}

/// `values` in `layout` back to state-major rows.
fn arrange_back(values: &[f64], n: usize, layout: Layout) -> Vec<f64> {
    match layout {
        Layout::StateMajor => values.to_vec(),
        Layout::JointMajor => {
            let len = values.len() / n;
            let mut rows = vec![0.0; values.len()];
            for k in 0..len {
                for i in 0..n {
                    rows[k * n + i] = values[i * len + k];
                }
            }
            rows
        }
    }
}

/// The scalar loop of `kernel`, state-major.
fn scalar_of(model: &Model, kernel: Kernel3, [q, qd, x]: &[Vec<f64>; 3]) -> Vec<f64> {
    reference(model, kernel, q, qd, x)
}

/// The scalar RNEA loop, state-major.
fn scalar(model: &Model, x: &[Vec<f64>; 3]) -> Vec<f64> {
    scalar_of(model, rnea, x)
}

/// Every layout in and out, through `rnea_batch_with` and `rnea_batch`, the
/// same for ABA, and `fk_batch`, `fk_batch_with` of every layout.
fn check_lanes_equal_scalar(model: &Model, lens: &[usize], seed: u64, what: &str) {
    let n = model.dof();
    let layouts = [Layout::JointMajor, Layout::StateMajor];
    let mut ws = LaneWorkspace::new(model);
    for &len in lens {
        let x = states(model, len, seed + len as u64);
        let want = scalar(model, &x);
        for lin in layouts {
            let c: Vec<Vec<f64>> = x.iter().map(|v| arrange(v, n, lin)).collect();
            let s = |i: usize| States::new(&c[i], n, lin);
            for lout in layouts {
                let want = bits(&arrange(&want, n, lout));
                let mut out = vec![f64::NAN; n * len];
                rnea_batch_with(
                    model,
                    &mut ws,
                    s(0),
                    s(1),
                    s(2),
                    StatesMut::new(&mut out, n, lout),
                )
                .unwrap();
                assert_eq!(
                    bits(&out),
                    want,
                    "{what}: rnea_batch_with, {len} states, {lin:?} -> {lout:?}"
                );
                out.fill(f64::NAN);
                rnea_batch(model, s(0), s(1), s(2), StatesMut::new(&mut out, n, lout)).unwrap();
                assert_eq!(
                    bits(&out),
                    want,
                    "{what}: rnea_batch, {len} states, {lin:?} -> {lout:?}"
                );
            }
            check_fk(
                model,
                &x[0],
                s(0),
                &format!("{what}: fk, {len} states, {lin:?}"),
            );
            // ABA at tau = RNEA's (the accelerations come back near x[2]),
            // and at the raw random third input
            for tau in [arrange(&want, n, lin), c[2].clone()] {
                let rows = [x[0].clone(), x[1].clone(), arrange_back(&tau, n, lin)];
                let want_aba = scalar_of(model, aba, &rows);
                let t = States::new(&tau, n, lin);
                for lout in layouts {
                    let want_aba = bits(&arrange(&want_aba, n, lout));
                    let mut out = vec![f64::NAN; n * len];
                    let o = StatesMut::new(&mut out, n, lout);
                    aba_batch_with(model, &mut ws, s(0), s(1), t, o).unwrap();
                    assert_eq!(bits(&out), want_aba, "{what}: aba_batch_with, {len} states");
                    out.fill(f64::NAN);
                    aba_batch(model, s(0), s(1), t, StatesMut::new(&mut out, n, lout)).unwrap();
                    assert_eq!(bits(&out), want_aba, "{what}: aba_batch, {len} states");
                }
            }
        }
    }
}

/// `fk_batch` and `fk_batch_with` of `q` (the state-major `rows` in some
/// layout) against `fk` state by state, bit for bit.
fn check_fk(model: &Model, rows: &[f64], q: States<'_>, what: &str) {
    let n = model.dof();
    let mut d = Data::new(model);
    let want: Vec<Se3> = rows.chunks(n).map(|qk| *fk(model, &mut d, qk)).collect();
    let pose_bits = |p: &[Se3]| -> Vec<u64> {
        p.iter()
            .flat_map(|t| {
                t.rotation
                    .iter()
                    .chain(t.translation.iter())
                    .map(|x| x.to_bits())
            })
            .collect()
    };
    let mut got = vec![Se3::identity(); want.len()];
    fk_batch(model, q, &mut got).unwrap();
    assert_eq!(pose_bits(&got), pose_bits(&want), "{what}: fk_batch");
    let mut ws = LaneWorkspace::new(model);
    got.fill(Se3::identity());
    fk_batch_with(model, &mut ws, q, &mut got).unwrap();
    assert_eq!(pose_bits(&got), pose_bits(&want), "{what}: fk_batch_with");
}

/// Lengths around the lane count, and past a block (1024).
const LENS: [usize; 9] = [1, 2, 3, LANES, LANES + 1, 2 * LANES + 3, 13, 64, 1024 + 5];

#[test]
fn lanes_equal_scalar_rnea_on_random_dh_robots() {
    for convention in [DhConvention::Standard, DhConvention::Modified] {
        for n in 1..=8 {
            let seed = 100 * n as u64 + (convention == DhConvention::Modified) as u64;
            let plain = random_dh_robot(&mut rng(seed), n, convention);
            check_lanes_equal_scalar(&plain, &LENS, seed, &format!("dh {convention:?} {n}"));
            // limits, drives (rotor inertia, gear, viscous and Coulomb friction)
            let full = random_full_dh_robot(&mut rng(seed + 7), n, convention);
            check_lanes_equal_scalar(
                &full,
                &LENS[..7],
                seed,
                &format!("full dh {convention:?} {n}"),
            );
        }
    }
}

#[test]
fn lanes_equal_scalar_rnea_on_random_trees() {
    // branches, roots in the middle, general unit axes, -y axes, placements
    // with general rotations, prismatic joints, drives
    for n in 1..=8 {
        for s in 0..3 {
            let seed = 1000 + 10 * n as u64 + s;
            let model = random_tree_robot(&mut rng(seed), n);
            check_lanes_equal_scalar(&model, &LENS[..8], seed, &format!("tree {n}/{s}"));
        }
    }
}

#[test]
fn lanes_equal_scalar_rnea_on_the_built_in_robots() {
    for name in ["scara", "ur5", "panda", "puma560"] {
        let model = kinodyn::library::builtin(name).unwrap();
        check_lanes_equal_scalar(&model, &[7, 1024 + 3], 5, name);
    }
}

#[test]
fn the_parallel_lane_path_equals_scalar_rnea_in_local_pools() {
    let model = random_full_dh_robot(&mut rng(77), 6, DhConvention::Standard);
    let n = model.dof();
    // not a whole number of blocks nor of lanes
    let len = PARALLEL_MIN + 3 * 1024 + 7;
    let x = states(&model, len, 77);
    let want = bits(&arrange(&scalar(&model, &x), n, Layout::JointMajor));
    let c: Vec<Vec<f64>> = x
        .iter()
        .map(|v| arrange(v, n, Layout::JointMajor))
        .collect();
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut out = vec![f64::NAN; n * len];
        pool.install(|| {
            rnea_batch(
                &model,
                States::joint_major(&c[0], n),
                States::joint_major(&c[1], n),
                States::joint_major(&c[2], n),
                StatesMut::joint_major(&mut out, n),
            )
        })
        .unwrap();
        assert_eq!(bits(&out), want, "{threads} threads");
        let want_aba = bits(&arrange(
            &scalar_of(&model, aba, &[x[0].clone(), x[1].clone(), x[2].clone()]),
            n,
            Layout::JointMajor,
        ));
        pool.install(|| {
            aba_batch(
                &model,
                States::joint_major(&c[0], n),
                States::joint_major(&c[1], n),
                States::joint_major(&c[2], n),
                StatesMut::joint_major(&mut out, n),
            )
        })
        .unwrap();
        assert_eq!(bits(&out), want_aba, "aba, {threads} threads");
        let mut poses = vec![Se3::identity(); len];
        pool.install(|| fk_batch(&model, States::joint_major(&c[0], n), &mut poses))
            .unwrap();
        let mut d = Data::new(&model);
        for (k, p) in poses.iter().enumerate() {
            assert_eq!(
                *p,
                *fk(&model, &mut d, &x[0][k * n..(k + 1) * n]),
                "fk {k}, {threads} threads"
            );
        }
    }
}

#[test]
fn a_workspace_of_another_model_is_refused() {
    let scara = kinodyn::library::scara();
    let ur5 = kinodyn::library::builtin("ur5").unwrap();
    let mut ws = LaneWorkspace::new(&ur5);
    assert_eq!(ws.dof(), 6);
    let x = vec![0.0; 8];
    let mut out = vec![7.0; 8];
    let e = rnea_batch_with(
        &scara,
        &mut ws,
        States::joint_major(&x, 4),
        States::joint_major(&x, 4),
        States::joint_major(&x, 4),
        StatesMut::joint_major(&mut out, 4),
    )
    .unwrap_err();
    assert!(e.to_string().contains("workspace is for 6 joints"), "{e}");
    assert!(out.iter().all(|&v| v == 7.0));
    let mut poses = vec![Se3::identity(); 2];
    assert!(fk_batch_with(&scara, &mut ws, States::joint_major(&x, 4), &mut poses).is_err());
    assert!(poses.iter().all(|p| *p == Se3::identity()));
    // sizes are checked as in rnea_batch; an empty batch is fine
    let mut ws = LaneWorkspace::new(&scara);
    assert!(
        rnea_batch_with(
            &scara,
            &mut ws,
            States::joint_major(&x, 4),
            States::joint_major(&x[..4], 4),
            States::joint_major(&x, 4),
            StatesMut::joint_major(&mut out, 4),
        )
        .is_err()
    );
    rnea_batch_with(
        &scara,
        &mut ws,
        States::joint_major(&[], 4),
        States::joint_major(&[], 4),
        States::joint_major(&[], 4),
        StatesMut::joint_major(&mut [], 4),
    )
    .unwrap();
}
