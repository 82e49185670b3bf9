#!/usr/bin/env bash
# Cross-check of kinodyn against Pinocchio on the same URDF files.
#
#   scripts/pinocchio-crosscheck.sh
#
# 1. makes (or reuses) a Python virtual environment with pin==4.1.0 and
#    example-robot-data==6.0.0 from PyPI in .cache/venv-pin;
# 2. exports every built-in kinodyn model to URDF (`kinodyn convert`);
# 3. runs scripts/pinocchio_crosscheck.py: Pinocchio's tool pose, Jacobian,
#    M(q), RNEA and ABA at seeded random states of the UR5 and the Panda of
#    example-robot-data and of the exported models, into target/crosscheck/;
# 4. runs crates/kinodyn/examples/crosscheck.rs, which loads the same URDF
#    files with kinodyn, computes the same quantities and prints the largest
#    errors (tolerance 1e-9 relative to max(1, |reference|));
# 5. runs crates/kinodyn/examples/joint_crosscheck.rs (kinodyn on 120 random
#    trees mixing every joint type, and on solo12, anymal_b, anymal_c and
#    talos with a floating base) and scripts/pinocchio_joints.py, which builds the same
#    models in Pinocchio and compares.
# See docs/crosscheck.md.
#
# Exit status: 0 all agree, 1 a value disagrees (or kinodyn, Pinocchio or
# the build fails on our files), 2 setup error (no python3/venv, pip failed).
#
# Environment: PINOCCHIO_VENV (default <repo>/.cache/venv-pin),
# CROSSCHECK_OUT (default <repo>/target/crosscheck), CROSSCHECK_STATES
# (default 100), CROSSCHECK_TOL (default 1e-9).
set -euo pipefail

die() { echo "pinocchio-crosscheck: $*" >&2; exit 2; }
fail() { echo "pinocchio-crosscheck: FAILED: $*" >&2; exit 1; }

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
venv=${PINOCCHIO_VENV:-$repo/.cache/venv-pin}
out=${CROSSCHECK_OUT:-$repo/target/crosscheck}
states=${CROSSCHECK_STATES:-100}
tol=${CROSSCHECK_TOL:-1e-9}
pins=(pin==4.1.0 example-robot-data==6.0.0)

# The environment is usable when it has exactly the pinned versions.
venv_ok() {
    [[ -x $venv/bin/python ]] && "$venv/bin/python" - "${pins[@]}" >/dev/null 2>&1 <<'EOF'
import sys
from importlib.metadata import version
import pinocchio  # noqa: F401 (must import, not just be listed)
sys.exit(any(version(p.split("==")[0]) != p.split("==")[1] for p in sys.argv[1:]))
EOF
}

# --- 1. the virtual environment (reused when it has the pinned versions)
if ! venv_ok; then
    if [[ -n ${PINOCCHIO_VENV:-} && -e $venv ]]; then
        die "PINOCCHIO_VENV=$venv exists but lacks ${pins[*]} (not touching it)"
    fi
    command -v python3 >/dev/null || die "python3 is not installed"
    echo "pinocchio-crosscheck: creating $venv with ${pins[*]} (about a minute)" >&2
    rm -rf "$venv"
    mkdir -p "$(dirname "$venv")"
    python3 -m venv "$venv" || die "python3 -m venv $venv failed (Debian: apt-get install python3-venv)"
    # --no-cache-dir: nothing is cached outside the repository
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-cache-dir "${pins[@]}" >&2 \
        || die "pip install ${pins[*]} failed"
    venv_ok || die "$venv still lacks ${pins[*]} after pip install"
fi
python=$venv/bin/python

# --- 2. build kinodyn and export the built-in models
cargo build -q -p kinodyn-cli -p kinodyn --bin kinodyn --example crosscheck --example joint_crosscheck \
    || fail "cargo build failed"
target_dir=${CARGO_TARGET_DIR:-$repo/target}
kinodyn=$target_dir/debug/kinodyn
crosscheck=$target_dir/debug/examples/crosscheck
mkdir -p "$out/urdf"
rm -f "$out"/*.json "$out"/urdf/*.urdf
mapfile -t robots < <("$kinodyn" robots --json | "$python" -c 'import json, sys; print("\n".join(r["name"] for r in json.load(sys.stdin)))') \
    || fail "kinodyn robots --json failed"
[[ ${#robots[@]} -gt 0 ]] || fail "kinodyn robots lists no model"
builtin_args=()
for r in "${robots[@]}"; do
    f=$out/urdf/$r.urdf
    if "$kinodyn" convert --help >/dev/null 2>&1; then
        "$kinodyn" convert "$r" "$f" >/dev/null || fail "kinodyn convert $r $f failed"
    else # before `kinodyn convert` existed: the same library call
        "$crosscheck" --export "$r" "$f" || fail "export of $r failed"
    fi
    builtin_args+=(--builtin "$r=$f")
done

# --- 3. Pinocchio's reference values
"$python" "$repo/scripts/pinocchio_crosscheck.py" "$out" --states "$states" "${builtin_args[@]}" >/dev/null \
    || fail "scripts/pinocchio_crosscheck.py failed"

# --- 4. kinodyn against them
status=0
"$crosscheck" --tol "$tol" "$out" || status=$?
[[ $status -eq 0 ]] || fail "kinodyn and Pinocchio disagree (exit $status; reference files in $out)"

# --- 5. every joint type and floating bases: kinodyn's results on random
# trees mixing every joint type (mimic joints, floating and fixed roots) and
# on example-robot-data's legged robots and humanoid loaded with a floating
# base, compared with the same models built in Pinocchio
erd=$("$python" -c 'import os, sysconfig; print(os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "share", "example-robot-data", "robots"))')
[[ -d $erd ]] || fail "example-robot-data not found in $venv"
joints_out=$out/joints
rm -rf "$joints_out"
urdf_args=()
for spec in solo12=solo_description/robots/solo12.urdf anymal_b=anymal_b_simple_description/robots/anymal.urdf \
    anymal_c=anymal_c_simple_description/urdf/anymal.urdf talos=talos_data/robots/talos_reduced.urdf; do
    f=$erd/${spec#*=}
    [[ -f $f ]] || fail "$f not found"
    urdf_args+=(--urdf "${spec%%=*}=$f")
done
"$target_dir/debug/examples/joint_crosscheck" "$joints_out" --models 120 --states "$states" "${urdf_args[@]}" \
    --package-path "example-robot-data=$(dirname "$erd")" \
    || fail "joint_crosscheck failed"
status=0
"$python" "$repo/scripts/pinocchio_joints.py" "$joints_out" --tol "$tol" --kinodyn "$kinodyn" || status=$?
[[ $status -eq 0 ]] || fail "kinodyn and Pinocchio disagree on the joint models (exit $status; files in $joints_out)"
