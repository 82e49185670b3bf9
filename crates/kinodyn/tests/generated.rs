//! The closed forms compiled: `benches/generated/{scara,puma560}.rs` are
//! what `symbolic::code::generate` writes today (regenerate them with
//! `KINODYN_BLESS=1 cargo test -p kinodyn --test main generated`), they
//! compute what RNEA and FK compute, and the generated C and Python do too.

use crate::support::{random_q, rng};
use kinodyn::Data;
use kinodyn::dynamics::rnea;
use kinodyn::kinematics::fk;
use kinodyn::symbolic::Symbols;
use kinodyn::symbolic::code::{Language, Quantities, generate};
use rand::Rng;

// (C and g are checked through tau)
#[allow(dead_code)]
#[rustfmt::skip]
#[path = "../benches/generated/scara.rs"]
mod scara_closed;

#[allow(dead_code)]
#[rustfmt::skip]
#[path = "../benches/generated/puma560.rs"]
mod puma560_closed;

/// The header the checked-in files start with.
fn file_text(robot: &str) -> String {
    let m = kinodyn::library::builtin(robot).unwrap();
    let code = generate(
        &m,
        Language::Rust,
        &[Quantities::Fk, Quantities::Dynamics],
        &mut Symbols::numeric(),
    )
    .unwrap();
    format!(
        "//! The {robot}'s FK and dynamics in closed form, for `benches/closed_form.rs`.\n\
         //! Written by `symbolic::code::generate`; `tests/generated.rs` checks they are\n\
         //! today's output and agree with FK and RNEA. Regenerate with\n\
         //! `KINODYN_BLESS=1 cargo test -p kinodyn --test main generated`.\n\n{code}"
    )
}

#[test]
fn generated_files_are_todays_output() {
    for robot in ["scara", "puma560"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("benches/generated/{robot}.rs"));
        let want = file_text(robot);
        if std::env::var_os("KINODYN_BLESS").is_some() {
            std::fs::write(&path, &want).unwrap();
        }
        let have = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            have == want,
            "{} is stale: regenerate with KINODYN_BLESS=1 cargo test -p kinodyn --test main generated",
            path.display()
        );
    }
}

/// The compiled closed forms agree with FK, the mass matrix and RNEA (with
/// the PUMA's armature and friction) at random states.
#[test]
fn generated_rust_equals_fk_and_rnea() {
    let mut rng = rng(811);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-11 * b.abs().max(1.0);
    for robot in ["scara", "puma560"] {
        let m = kinodyn::library::builtin(robot).unwrap();
        let mut data = Data::new(&m);
        for _ in 0..200 {
            let q = random_q(&mut rng, &m);
            let qd: Vec<f64> = (0..m.dof()).map(|_| rng.random_range(-2.0..2.0)).collect();
            let qdd: Vec<f64> = (0..m.dof()).map(|_| rng.random_range(-2.0..2.0)).collect();
            let (mut pose, mut tau) = ([0.0; 12], vec![0.0; m.dof()]);
            let mut mass = vec![0.0; m.dof() * m.dof()];
            let mut grav = vec![0.0; m.dof()];
            match robot {
                "scara" => {
                    let a = |v: &[f64]| -> [f64; 4] { v.try_into().unwrap() };
                    scara_closed::scara_fk(&a(&q), &mut pose);
                    let mut t = [0.0; 4];
                    scara_closed::scara_inverse_dynamics(&a(&q), &a(&qd), &a(&qdd), &mut t);
                    tau.copy_from_slice(&t);
                    let mut mm = [0.0; 16];
                    scara_closed::scara_mass_matrix(&a(&q), &mut mm);
                    mass.copy_from_slice(&mm);
                    scara_closed::scara_gravity(&a(&q), &mut t);
                    grav.copy_from_slice(&t);
                }
                _ => {
                    let a = |v: &[f64]| -> [f64; 6] { v.try_into().unwrap() };
                    puma560_closed::puma560_fk(&a(&q), &mut pose);
                    let mut t = [0.0; 6];
                    puma560_closed::puma560_inverse_dynamics(&a(&q), &a(&qd), &a(&qdd), &mut t);
                    tau.copy_from_slice(&t);
                    let mut mm = [0.0; 36];
                    puma560_closed::puma560_mass_matrix(&a(&q), &mut mm);
                    mass.copy_from_slice(&mm);
                    puma560_closed::puma560_gravity(&a(&q), &mut t);
                    grav.copy_from_slice(&t);
                }
            }
            let want = rnea(&m, &mut data, &q, &qd, &qdd).clone();
            for j in 0..m.dof() {
                assert!(
                    close(tau[j], want[j]),
                    "{robot} tau{j}: {} vs {}",
                    tau[j],
                    want[j]
                );
            }
            let gg = kinodyn::dynamics::lagrange::gravity_vector(&m, &mut data, &q).clone();
            for j in 0..m.dof() {
                assert!(
                    close(grav[j], gg[j]),
                    "{robot} g{j}: {} vs {}",
                    grav[j],
                    gg[j]
                );
            }
            let mm = kinodyn::dynamics::lagrange::mass_matrix(&m, &mut data, &q).clone();
            let n = m.dof();
            for r in 0..n {
                for c in 0..n {
                    assert!(close(mass[r * n + c], mm[(r, c)]), "{robot} M[{r}][{c}]");
                }
            }
            let t = fk(&m, &mut data, &q);
            for i in 0..3 {
                assert!(close(pose[i], t.translation[i]), "{robot} p{i}");
                for j in 0..3 {
                    assert!(
                        close(pose[3 + 3 * i + j], t.rotation[(i, j)]),
                        "{robot} R{i}{j}"
                    );
                }
            }
        }
    }
}

/// The generated C compiles (`gcc -std=c99 -Wall -Werror`) and the generated
/// Python runs, and both give RNEA's forces at a state.
#[test]
fn generated_c_python_and_matlab_equal_rnea() {
    let m = kinodyn::library::builtin("puma560").unwrap();
    let q = [0.3, -0.7, 1.1, 0.2, -0.4, 0.9];
    let qd = [0.5, -0.2, 0.1, 0.7, -1.1, 0.3];
    let qdd = [-0.4, 0.8, 0.2, -0.3, 0.6, 1.2];
    let want = rnea(&m, &mut Data::new(&m), &q, &qd, &qdd).clone();
    let dir = std::env::temp_dir().join(format!("kinodyn-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let parse = |out: &[u8]| -> Vec<f64> {
        String::from_utf8_lossy(out)
            .split_whitespace()
            .map(|s| {
                s.trim_matches(|c| c == '[' || c == ']' || c == ',')
                    .parse()
                    .unwrap()
            })
            .collect()
    };
    let check = |got: Vec<f64>, what: &str| {
        assert_eq!(got.len(), 6, "{what}");
        for j in 0..6 {
            assert!(
                (got[j] - want[j]).abs() <= 1e-10 * want[j].abs().max(1.0),
                "{what} tau{j}: {} vs {}",
                got[j],
                want[j]
            );
        }
    };
    let mut symbols = Symbols::numeric();
    let c = generate(&m, Language::C, &[Quantities::Dynamics], &mut symbols).unwrap();
    let main = format!(
        "{c}\n#include <stdio.h>\nint main(void) {{\n  const double q[6] = {{{}}}, qd[6] = {{{}}}, qdd[6] = {{{}}};\n  double tau[6];\n  puma560_inverse_dynamics(q, qd, qdd, tau);\n  for (int i = 0; i < 6; i++) printf(\"%.17g\\n\", tau[i]);\n  return 0;\n}}\n",
        list(&q),
        list(&qd),
        list(&qdd)
    );
    std::fs::write(dir.join("dyn.c"), main).unwrap();
    let built = std::process::Command::new("gcc")
        .args([
            "-std=c99", "-Wall", "-Werror", "-O1", "dyn.c", "-o", "dyn", "-lm",
        ])
        .current_dir(&dir)
        .output();
    match built {
        Ok(o) if o.status.success() => {
            let run = std::process::Command::new(dir.join("dyn"))
                .output()
                .unwrap();
            check(parse(&run.stdout), "C");
        }
        Ok(o) => panic!("gcc failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => eprintln!("no gcc ({e}): the C check is skipped"),
    }
    let py = generate(
        &m,
        Language::Python,
        &[Quantities::Dynamics],
        &mut Symbols::numeric(),
    )
    .unwrap();
    let script = format!(
        "{py}\nprint(*puma560_inverse_dynamics([{}], [{}], [{}]))\n",
        list(&q),
        list(&qd),
        list(&qdd)
    );
    std::fs::write(dir.join("dyn.py"), script).unwrap();
    match std::process::Command::new("python3")
        .arg(dir.join("dyn.py"))
        .output()
    {
        Ok(o) if o.status.success() => check(parse(&o.stdout), "Python"),
        Ok(o) => panic!("python failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => eprintln!("no python3 ({e}): the Python check is skipped"),
    }
    // with symbolic parameters, their values passed as p
    let mut symbols = Symbols::symbolic();
    let py = generate(&m, Language::Python, &[Quantities::Dynamics], &mut symbols).unwrap();
    let script = format!(
        "{py}\nprint(*puma560_inverse_dynamics([{}], [{}], [{}], [{}]))\n",
        list(&q),
        list(&qd),
        list(&qdd),
        list(&symbols.values)
    );
    std::fs::write(dir.join("dyn_p.py"), script).unwrap();
    match std::process::Command::new("python3")
        .arg(dir.join("dyn_p.py"))
        .output()
    {
        Ok(o) if o.status.success() => check(parse(&o.stdout), "Python, parameters"),
        Ok(o) => panic!("python failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => eprintln!("no python3 ({e}): the Python check is skipped"),
    }
    // MATLAB: the file's first function is the entry, named as the file
    let ml = generate(
        &m,
        Language::Matlab,
        &[Quantities::Dynamics],
        &mut Symbols::numeric(),
    )
    .unwrap();
    let functions: Vec<&str> = ml.lines().filter(|l| l.starts_with("function ")).collect();
    assert_eq!(
        functions[0],
        "function [mass_matrix, coriolis, gravity, inverse_dynamics] = puma560_dynamics(q, qd, qdd)"
    );
    assert_eq!(functions.len(), 5);
    assert_eq!(ml.lines().filter(|l| *l == "end").count(), 5);
    std::fs::write(dir.join("puma560_dynamics.m"), ml).unwrap();
    let mm = kinodyn::dynamics::lagrange::mass_matrix(&m, &mut Data::new(&m), &q).clone();
    let eval = format!(
        "[M, C, g, tau] = puma560_dynamics([{}], [{}], [{}]); printf('%.17g\\n', tau, M(2, 3), M(3, 2), M(1, 6));",
        list(&q),
        list(&qd),
        list(&qdd)
    );
    match std::process::Command::new("octave-cli")
        .args(["--no-gui", "--quiet", "--no-init-file", "--eval", &eval])
        .current_dir(&dir)
        .output()
    {
        Ok(o) if o.status.success() => {
            let got = parse(&o.stdout);
            assert_eq!(got.len(), 9, "Octave printed {got:?}");
            check(got[..6].to_vec(), "MATLAB (Octave)");
            for (v, want) in got[6..].iter().zip([mm[(1, 2)], mm[(2, 1)], mm[(0, 5)]]) {
                assert!(
                    (v - want).abs() <= 1e-10 * want.abs().max(1.0),
                    "M: {v} vs {want}"
                );
            }
        }
        Ok(o) => panic!("octave failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) if std::env::var_os("KINODYN_REQUIRE_OCTAVE").is_some() => {
            panic!("KINODYN_REQUIRE_OCTAVE is set but octave-cli does not run: {e}")
        }
        Err(e) => eprintln!("no octave-cli ({e}): the MATLAB check is skipped"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
