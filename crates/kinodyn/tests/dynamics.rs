//! Dynamics: RNEA, CRBA, ABA and the Euler–Lagrange model against each
//! other on random robots, against finite differences, and against the
//! Pinocchio oracle for the SCARA.

use crate::support::{
    close, random_dh_robot, random_drive, random_payload, random_q, random_tree_robot, rng, scara,
};
use kinodyn::dynamics::{
    aba, check_mass, crba, forward_dynamics_cholesky, gravity_torques, kinetic_energy, lagrange,
    nonlinear_effects, potential_energy, rnea, rnea_with_wrench,
};
use kinodyn::kinematics::tool_jacobian;
use kinodyn::math::{DMat, DVec, Vec6};
use kinodyn::model::dh::DhConvention;
use kinodyn::{Data, Model, ReferenceFrame};
use rand::Rng;

fn oracle() -> serde_json::Value {
    serde_json::from_str(include_str!("fixtures/scara_pinocchio.json")).expect("fixture parses")
}

fn vecf(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn matf(v: &serde_json::Value) -> DMat {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(vecf).collect();
    DMat::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

/// Random robots of every kind the model supports: both D-H conventions,
/// trees with arbitrary axes, with drives and payloads.
fn random_robot(r: &mut rand_chacha::ChaCha8Rng, case: usize) -> Model {
    let n = r.random_range(1..=7);
    let m = match case % 3 {
        0 => random_dh_robot(r, n, DhConvention::Standard),
        1 => random_dh_robot(r, n, DhConvention::Modified),
        _ => random_tree_robot(r, n),
    };
    // give every link mass (trees may have massless links) so M(q) is regular, and random drives/payload
    let mut parts = m.parts().clone();
    for l in &mut parts.links {
        if l.inertial.is_none() {
            l.inertial = Some(crate::support::random_inertial(r));
        }
    }
    for j in &mut parts.joints {
        j.drive = random_drive(r);
    }
    parts.payload = r.random_bool(0.4).then(|| random_payload(r));
    Model::from_parts(parts).expect("valid")
}

fn random_vec(r: &mut rand_chacha::ChaCha8Rng, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| r.random_range(-s..s)).collect()
}

#[test]
fn scara_matches_the_pinocchio_oracle() {
    let o = oracle();
    let m = scara();
    let mut d = Data::new(&m);
    for case in o["dynamics"].as_array().expect("cases") {
        let name = case["name"].as_str().unwrap();
        let (q, qd, qdd) = (vecf(&case["q"]), vecf(&case["qd"]), vecf(&case["qdd"]));
        let want_m = matf(&case["M"]);
        let m_crba = crba(&m, &mut d, &q).clone();
        close(
            m_crba.as_slice(),
            want_m.as_slice(),
            1e-9,
            &format!("{name} CRBA M"),
        );
        let m_lag = lagrange::mass_matrix(&m, &mut d, &q).clone();
        close(
            m_lag.as_slice(),
            want_m.as_slice(),
            1e-9,
            &format!("{name} Lagrange M"),
        );
        let g = gravity_torques(&m, &mut d, &q).clone();
        close(
            g.as_slice(),
            &vecf(&case["g"]),
            1e-9,
            &format!("{name} RNEA g"),
        );
        let g = lagrange::gravity_vector(&m, &mut d, &q).clone();
        close(
            g.as_slice(),
            &vecf(&case["g"]),
            1e-9,
            &format!("{name} Lagrange g"),
        );
        let c = lagrange::coriolis_matrix(&m, &mut d, &q, &qd).clone();
        let cqd = &c * DVec::from_column_slice(&qd);
        close(
            cqd.as_slice(),
            &vecf(&case["C_qd"]),
            1e-9,
            &format!("{name} Lagrange C qd"),
        );
        let tau = rnea(&m, &mut d, &q, &qd, &qdd).clone();
        close(
            tau.as_slice(),
            &vecf(&case["tau_rnea"]),
            1e-9,
            &format!("{name} RNEA tau"),
        );
        let tau = lagrange::inverse_dynamics(&m, &mut d, &q, &qd, &qdd).clone();
        close(
            tau.as_slice(),
            &vecf(&case["tau_rnea"]),
            1e-9,
            &format!("{name} Lagrange tau"),
        );
        let back = aba(&m, &mut d, &q, &qd, &vecf(&case["tau_rnea"])).clone();
        close(back.as_slice(), &qdd, 1e-9, &format!("{name} ABA"));
    }
    // the report's trajectory at 11 samples
    for s in o["trajectory_4567"]["samples_11"]
        .as_array()
        .expect("samples")
    {
        let tau = rnea(
            &m,
            &mut d,
            &vecf(&s["q"]),
            &vecf(&s["qd"]),
            &vecf(&s["qdd"]),
        )
        .clone();
        close(
            tau.as_slice(),
            &vecf(&s["tau_rnea"]),
            1e-9,
            &format!("trajectory t={}", s["t"]),
        );
        let tl = lagrange::inverse_dynamics(
            &m,
            &mut d,
            &vecf(&s["q"]),
            &vecf(&s["qd"]),
            &vecf(&s["qdd"]),
        )
        .clone();
        close(
            tl.as_slice(),
            &vecf(&s["tau_rnea"]),
            1e-9,
            &format!("trajectory Lagrange t={}", s["t"]),
        );
    }
}

/// SCARA.md: the force that holds joint 4 still is -m4 g = -1.4715 N, and
/// gravity loads no other joint.
#[test]
fn scara_static_force_on_joint_4() {
    let m = scara();
    let mut d = Data::new(&m);
    let mut r = rng(1);
    for _ in 0..100 {
        let q = random_q(&mut r, &m);
        let g = gravity_torques(&m, &mut d, &q).clone();
        assert!((g[3] + 1.4715).abs() < 1e-12, "{g}");
        for k in 0..3 {
            assert!(g[k].abs() < 1e-12, "{g}");
        }
        let gl = lagrange::gravity_vector(&m, &mut d, &q).clone();
        assert!((gl[3] + 1.4715).abs() < 1e-12 && gl.rows(0, 3).amax() < 1e-12);
    }
}

#[test]
fn rnea_lagrange_and_crba_agree_on_random_robots() {
    let mut r = rng(31);
    for case in 0..300 {
        let m = random_robot(&mut r, case);
        let n = m.dof();
        let mut d = Data::new(&m);
        let q = random_q(&mut r, &m);
        let qd = random_vec(&mut r, n, 2.0);
        let qdd = random_vec(&mut r, n, 3.0);
        let tau = rnea(&m, &mut d, &q, &qd, &qdd).clone();
        let tau_l = lagrange::inverse_dynamics(&m, &mut d, &q, &qd, &qdd).clone();
        close(
            tau_l.as_slice(),
            tau.as_slice(),
            1e-9,
            &format!("case {case}: Lagrange vs RNEA"),
        );
        let mm = crba(&m, &mut d, &q).clone();
        let nle = nonlinear_effects(&m, &mut d, &q, &qd).clone();
        let tau_c = &mm * DVec::from_column_slice(&qdd) + nle;
        close(
            tau_c.as_slice(),
            tau.as_slice(),
            1e-9,
            &format!("case {case}: CRBA qdd + nle vs RNEA"),
        );
        let ml = lagrange::mass_matrix(&m, &mut d, &q).clone();
        close(
            ml.as_slice(),
            mm.as_slice(),
            1e-9,
            &format!("case {case}: Lagrange M vs CRBA"),
        );
        assert!(
            (&mm - mm.transpose()).amax() == 0.0,
            "CRBA fills both triangles symmetrically"
        );
        // forward dynamics inverts inverse dynamics, both ways of doing it
        let back = aba(&m, &mut d, &q, &qd, tau.as_slice()).clone();
        close(
            back.as_slice(),
            &qdd,
            1e-9,
            &format!("case {case}: ABA(RNEA)"),
        );
        let back = forward_dynamics_cholesky(&m, &mut d, &q, &qd, tau.as_slice()).clone();
        close(
            back.as_slice(),
            &qdd,
            1e-9,
            &format!("case {case}: Cholesky(RNEA)"),
        );
        // gravity two ways
        let g = gravity_torques(&m, &mut d, &q).clone();
        let gl = lagrange::gravity_vector(&m, &mut d, &q).clone();
        close(
            gl.as_slice(),
            g.as_slice(),
            1e-9,
            &format!("case {case}: g"),
        );
    }
}

#[test]
fn mass_matrix_partials_match_finite_differences() {
    let mut r = rng(41);
    let h = 1e-6;
    for case in 0..100 {
        let m = random_robot(&mut r, case);
        let n = m.dof();
        let mut d = Data::new(&m);
        let q = random_q(&mut r, &m);
        let dm: Vec<DMat> = lagrange::mass_matrix_partials(&m, &mut d, &q).to_vec();
        for k in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += h;
            qm[k] -= h;
            let mp = crba(&m, &mut d, &qp).clone();
            let mmn = crba(&m, &mut d, &qm).clone();
            let fd = (mp - mmn) / (2.0 * h);
            let scale = fd.amax().max(1.0);
            let err = (&dm[k] - &fd).amax();
            assert!(
                err < 1e-6 * scale,
                "case {case} dM/dq{k}: error {err:.3e}\n{}\nvs\n{fd}",
                dm[k]
            );
        }
    }
}

#[test]
fn christoffel_c_makes_mdot_minus_2c_skew_and_g_is_the_energy_gradient() {
    let mut r = rng(43);
    let h = 1e-6;
    for case in 0..100 {
        let m = random_robot(&mut r, case);
        let n = m.dof();
        let mut d = Data::new(&m);
        let q = random_q(&mut r, &m);
        let qd = random_vec(&mut r, n, 2.0);
        let c = lagrange::coriolis_matrix(&m, &mut d, &q, &qd).clone();
        let dm: Vec<DMat> = d_partials(&m, &mut d, &q);
        let mut mdot = DMat::zeros(n, n);
        for k in 0..n {
            mdot += &dm[k] * qd[k];
        }
        let skew = &mdot - &c * 2.0;
        let s = (&skew + skew.transpose()).amax();
        assert!(
            s < 1e-9 * mdot.amax().max(1.0),
            "case {case}: Mdot - 2C not skew ({s:.3e})"
        );
        // g(q) = dV/dq by central differences of the potential energy
        let g = lagrange::gravity_vector(&m, &mut d, &q).clone();
        for k in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += h;
            qm[k] -= h;
            let fd =
                (potential_energy(&m, &mut d, &qp) - potential_energy(&m, &mut d, &qm)) / (2.0 * h);
            assert!(
                (fd - g[k]).abs() < 1e-6 * g.amax().max(1.0),
                "case {case}: dV/dq{k} {fd} vs g {}",
                g[k]
            );
        }
        // kinetic energy = 1/2 qd^T M qd
        let mm = crba(&m, &mut d, &q).clone();
        let qdv = DVec::from_column_slice(&qd);
        let ke = 0.5 * qdv.dot(&(&mm * &qdv));
        let ke2 = kinetic_energy(&m, &mut d, &q, &qd);
        assert!(
            (ke - ke2).abs() < 1e-12 * ke.max(1.0),
            "case {case}: KE {ke2} vs {ke}"
        );
    }
}

fn d_partials(m: &Model, d: &mut Data, q: &[f64]) -> Vec<DMat> {
    lagrange::mass_matrix_partials(m, d, q).to_vec()
}

#[test]
fn external_wrench_enters_as_minus_j_transpose() {
    let mut r = rng(51);
    for case in 0..100 {
        let m = random_robot(&mut r, case);
        let n = m.dof();
        let mut d = Data::new(&m);
        let q = random_q(&mut r, &m);
        let qd = random_vec(&mut r, n, 1.0);
        let qdd = random_vec(&mut r, n, 1.0);
        let w = Vec6::from_iterator((0..6).map(|_| r.random_range(-20.0..20.0)));
        let base = rnea(&m, &mut d, &q, &qd, &qdd).clone();
        let with = rnea_with_wrench(&m, &mut d, &q, &qd, &qdd, &w).clone();
        let j = tool_jacobian(&m, &mut d, &q, ReferenceFrame::World).clone();
        let want = base - j.transpose() * DVec::from_column_slice(w.as_slice());
        close(
            with.as_slice(),
            want.as_slice(),
            1e-9,
            &format!("case {case}"),
        );
    }
}

#[test]
fn payload_adds_its_weight_through_the_tool_jacobian() {
    let mut r = rng(61);
    for case in 0..50 {
        let base = random_robot(&mut r, case);
        let mut parts = base.parts().clone();
        parts.payload = None;
        let bare = Model::from_parts(parts.clone()).expect("valid");
        let mass = r.random_range(0.1..3.0);
        parts.payload = Some(kinodyn::Inertial::point_mass(
            mass,
            kinodyn::math::Vec3::zeros(),
        ));
        let loaded = Model::from_parts(parts).expect("valid");
        let mut d = Data::new(&bare);
        let q = random_q(&mut r, &bare);
        let g0 = gravity_torques(&bare, &mut d, &q).clone();
        let g1 = gravity_torques(&loaded, &mut d, &q).clone();
        let j = tool_jacobian(&bare, &mut d, &q, ReferenceFrame::World).clone();
        let weight = bare.gravity() * mass;
        let jv = j.rows(0, 3);
        let want = g0 - jv.transpose() * weight;
        close(
            g1.as_slice(),
            want.as_slice(),
            1e-9,
            &format!("case {case}"),
        );
    }
}

#[test]
fn drives_add_armature_and_friction() {
    let m0 = scara();
    let mut parts = m0.parts().clone();
    parts.joints[1].drive = kinodyn::Drive {
        rotor_inertia: 2e-5,
        gear_ratio: 50.0,
        viscous: 0.3,
        coulomb: 0.2,
    };
    let m1 = Model::from_parts(parts).expect("valid");
    let mut d = Data::new(&m0);
    let (q, qd, qdd) = (
        [0.3, 0.4, -0.2, 0.05],
        [0.1, -0.5, 0.2, 0.0],
        [0.2, 1.5, -0.3, 0.1],
    );
    let t0 = rnea(&m0, &mut d, &q, &qd, &qdd).clone();
    let t1 = rnea(&m1, &mut d, &q, &qd, &qdd).clone();
    let extra = 50.0 * 50.0 * 2e-5 * 1.5 + 0.3 * -0.5 - 0.2;
    assert!(
        (t1[1] - t0[1] - extra).abs() < 1e-12,
        "{} vs {}",
        t1[1] - t0[1],
        extra
    );
    for k in [0, 2, 3] {
        assert!((t1[k] - t0[k]).abs() < 1e-12);
    }
    // and the other methods see the same drive
    let tl = lagrange::inverse_dynamics(&m1, &mut d, &q, &qd, &qdd).clone();
    close(tl.as_slice(), t1.as_slice(), 1e-12, "Lagrange with drive");
    let back = aba(&m1, &mut d, &q, &qd, t1.as_slice()).clone();
    close(back.as_slice(), &qdd, 1e-12, "ABA with drive");
}

#[test]
fn a_joint_that_moves_no_mass_is_reported() {
    let mut parts = scara().parts().clone();
    parts.links[3].inertial = None;
    let m = Model::from_parts(parts).expect("valid kinematically");
    let e = check_mass(&m).unwrap_err().to_string();
    assert!(
        e.contains("joint 4 (b4)") && e.contains("moves no mass"),
        "{e}"
    );
    assert!(check_mass(&scara()).is_ok());
}
