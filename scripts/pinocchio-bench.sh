#!/usr/bin/env bash
# Pinocchio's C++ speed on this machine, as a yardstick for kinodyn.
#
#   scripts/pinocchio-bench.sh [--robot scara|ur5|panda|all]... [BENCH OPTIONS]
#   scripts/pinocchio-bench.sh --setup      # environment and binary only
#
# 1. makes (or reuses) the Python virtual environment .cache/venv-pin of
#    scripts/pinocchio-crosscheck.sh (pin==4.1.0, example-robot-data==6.0.0)
#    and adds cmeel-eigen and cmeel-urdfdom-headers to it: the `pin` wheel
#    ships Pinocchio's headers and shared libraries under
#    site-packages/cmeel.prefix but not the headers of Eigen and urdfdom;
# 2. compiles scripts/pinocchio_bench.cpp against those headers and links
#    the wheel's libpinocchio_parsers.so (rpath into cmeel.prefix/lib), into
#    target/pinocchio-bench/pinocchio_bench. The binary is kept and rebuilt
#    only when the source, the flags, the compiler or the wheel change: a
#    build takes minutes (Pinocchio's templates, -O3);
# 3. runs it on each robot and prints one JSON line per robot on stdout:
#    {"robot": ..., "fk": ns, "jacobian": ns, "rnea": ns, "crba": ns,
#     "aba": ns, "crba_world": ns, "aba_world": ns, ...}.
#
# Robots: scara (models/scara.urdf, kinodyn's export: tool and gravity from
# its <kinodyn> element), ur5 (example-robot-data's ur5_robot.urdf, tool
# tool0), panda (example-robot-data's panda.urdf, fingers locked at 0, tool
# panda_hand_tcp). BENCH OPTIONS (--states N, --batches B, --batch-ms T,
# --seed S) go to the binary; see the header of scripts/pinocchio_bench.cpp.
# --setup prints `bin=PATH`, `erd=DIR` (example-robot-data's share folder,
# the root of its `package://example-robot-data/` URIs) and `python=PATH`
# (the environment's interpreter) instead.
# See docs/PERFORMANCE.md. Not run by CI.
#
# Exit status: 0 ok, 1 the benchmark failed on a robot, 2 setup failed (no
# python3/venv/g++, pip failed, the build failed, bad arguments).
#
# Environment: PINOCCHIO_VENV (default <repo>/.cache/venv-pin; an existing
# environment given here is used, never modified), PINBENCH_OUT (default
# <repo>/target/pinocchio-bench), CXX (default g++).
set -euo pipefail

die() { echo "pinocchio-bench: $*" >&2; exit 2; }

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
venv=${PINOCCHIO_VENV:-$repo/.cache/venv-pin}
out=${PINBENCH_OUT:-${CARGO_TARGET_DIR:-$repo/target}/pinocchio-bench}
cxx=${CXX:-g++}
pins=(pin==4.1.0 example-robot-data==6.0.0)
# The versions pip resolves next to pin 4.1.0: the wheel was built with
# Eigen 3.4.1 (eigenpy 3.13's build requirement) and urdfdom_headers 3.0.0
# (PINOCCHIO_URDFDOM_HEADERS_*_VERSION in its pinocchioTargets.cmake).
extras=(cmeel-eigen==3.4.1 cmeel-urdfdom-headers==3.0.0)

# --- arguments
setup_only=0
robots=()
bench_args=()
while [[ $# -gt 0 ]]; do
    case $1 in
        --setup) setup_only=1 ;;
        --robot)
            [[ $# -ge 2 ]] || die "--robot needs a value"
            case $2 in
                scara | ur5 | panda) robots+=("$2") ;;
                all) robots+=(scara ur5 panda) ;;
                *) die "--robot $2: one of scara, ur5, panda, all" ;;
            esac
            shift ;;
        --states | --batches | --batch-ms | --seed)
            [[ $# -ge 2 ]] || die "$1 needs a value"
            bench_args+=("$1" "$2"); shift ;;
        -h | --help) sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"; exit 0 ;;
        *) die "unknown argument $1 (see --help)" ;;
    esac
    shift
done
[[ ${#robots[@]} -gt 0 ]] || robots=(scara ur5 panda)

# --- 1. the virtual environment
# Usable when it has exactly the pinned versions (and pinocchio imports).
venv_has() {
    [[ -x $venv/bin/python ]] && "$venv/bin/python" - "$@" >/dev/null 2>&1 <<'EOF'
import sys
from importlib.metadata import version
import pinocchio  # noqa: F401 (must import, not just be listed)
sys.exit(any(version(p.split("==")[0]) != p.split("==")[1] for p in sys.argv[1:]))
EOF
}
pip_install() {
    # --no-cache-dir: nothing is cached outside the repository
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-cache-dir "$@" >&2
}

if ! venv_has "${pins[@]}" "${extras[@]}"; then
    if [[ -n ${PINOCCHIO_VENV:-} && -e $venv ]]; then
        die "PINOCCHIO_VENV=$venv lacks ${pins[*]} ${extras[*]} (not touching it)"
    fi
    if ! venv_has "${pins[@]}"; then
        command -v python3 >/dev/null || die "python3 is not installed"
        echo "pinocchio-bench: creating $venv with ${pins[*]} ${extras[*]} (about a minute)" >&2
        rm -rf "$venv"
        mkdir -p "$(dirname "$venv")"
        python3 -m venv "$venv" || die "python3 -m venv $venv failed (Debian: apt-get install python3-venv)"
        pip_install "${pins[@]}" "${extras[@]}" || die "pip install ${pins[*]} ${extras[*]} failed"
    else # the cross-check's environment: add the headers
        echo "pinocchio-bench: adding ${extras[*]} to $venv" >&2
        pip_install "${extras[@]}" || die "pip install ${extras[*]} failed"
    fi
    venv_has "${pins[@]}" "${extras[@]}" || die "$venv still lacks ${pins[*]} ${extras[*]} after pip install"
fi
site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["platlib"])') \
    || die "cannot ask $venv/bin/python for its site-packages"
prefix=$site/cmeel.prefix
erd=$prefix/share/example-robot-data
for f in include/pinocchio/parsers/urdf.hpp include/eigen3/Eigen/Core \
    include/urdfdom_headers/urdf_model/model.h lib/libpinocchio_parsers.so \
    share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf; do
    [[ -e $prefix/$f ]] || die "$prefix/$f is missing"
done

# --- 2. the binary (cached; rebuilt when its inputs change)
command -v "$cxx" >/dev/null || die "$cxx is not installed (Debian: apt-get install g++)"
src=$repo/scripts/pinocchio_bench.cpp
bin=$out/pinocchio_bench
# EIGEN_MAX_ALIGN_BYTES=16 and EIGEN_MALLOC_ALREADY_ALIGNED=1: the wheel is
# built for baseline x86-64 (SSE2, 16-byte Eigen alignment); with
# -march=native on an AVX machine Eigen would otherwise align fixed-size
# members to 32 bytes, and pinocchio::Model/Data built by the wheel's
# URDF parser would have another layout than this program's (it crashes).
# The BOOST_* and PINOCCHIO_URDFDOM_* definitions are the ones the wheel's
# pinocchioTargets.cmake exports. No PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION:
# the timed algorithms are compiled here, from the headers, with -O3
# -march=native (the wheel's own instantiations are built for baseline
# x86-64); only the URDF parser is the wheel's code.
cxxflags=(-std=c++17 -O3 -march=native -DNDEBUG
    -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
    -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3
    -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0
    -w)
includes=(-isystem "$prefix/include" -isystem "$prefix/include/eigen3"
    -isystem "$prefix/include/urdfdom_headers")
# libpinocchio_parsers: pinocchio::urdf's non-template part (it pulls in
# libpinocchio_default, libcoal, boost and tinyxml2 through its own RUNPATH);
# liburdfdom_model: urdf::parseURDFFile, called from Pinocchio's headers.
# console_bridge, urdfdom_world/sensor and boost_filesystem/serialization
# come in as their dependencies; all of them live in cmeel.prefix/lib.
ldflags=(-L"$prefix/lib" -Wl,-rpath,"$prefix/lib" -Wl,--as-needed
    -lpinocchio_parsers -lpinocchio_default -lurdfdom_model)
stamp_of() {
    {
        sha256sum "$src" | cut -d' ' -f1
        "$cxx" --version | head -n1
        printf '%s\n' "$prefix" "${cxxflags[@]}" "${ldflags[@]}"
        "$venv/bin/python" -c 'from importlib.metadata import version as v; print(v("pin"), v("cmeel-eigen"), v("cmeel-urdfdom-headers"))'
    } | sha256sum | cut -d' ' -f1
}
stamp=$(stamp_of)
if [[ ! -x $bin || ! -f $bin.stamp || $(cat "$bin.stamp") != "$stamp" ]]; then
    mkdir -p "$out"
    echo "pinocchio-bench: compiling scripts/pinocchio_bench.cpp (-O3 -march=native; takes minutes)" >&2
    t0=$SECONDS
    "$cxx" "${cxxflags[@]}" "${includes[@]}" "$src" -o "$bin.tmp" "${ldflags[@]}" \
        || die "compiling $src failed"
    mv -f "$bin.tmp" "$bin"
    echo "$stamp" >"$bin.stamp"
    echo "pinocchio-bench: built $bin in $((SECONDS - t0)) s" >&2
fi

if [[ $setup_only -eq 1 ]]; then
    printf 'bin=%s\nerd=%s\npython=%s\n' "$bin" "$erd" "$venv/bin/python"
    exit 0
fi

# --- 3. the robots
status=0
for r in "${robots[@]}"; do
    case $r in
        scara) args=("$repo/models/scara.urdf" --name scara) ;;
        ur5) args=("$erd/robots/ur_description/urdf/ur5_robot.urdf" --name ur5 --tool tool0) ;;
        panda) args=("$erd/robots/panda_description/urdf/panda.urdf" --name panda --tool panda_hand_tcp
            --lock panda_finger_joint1 --lock panda_finger_joint2) ;;
    esac
    "$bin" "${args[@]}" "${bench_args[@]}" || {
        echo "pinocchio-bench: the benchmark failed on $r" >&2
        status=1
    }
done
exit "$status"
