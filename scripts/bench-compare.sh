#!/usr/bin/env bash
# kinodyn's speed against Pinocchio's, measured in one run on this machine.
#
#   scripts/bench-compare.sh [--json] [--rounds N] [--robot scara|ur5|panda]... [--target R]
#
# Builds kinodyn (cargo build --release -p kinodyn-cli) and Pinocchio's C++
# benchmark (scripts/pinocchio-bench.sh, cached; the first build takes
# minutes), then for each robot runs the two benchmarks alternately, N rounds
# each (default 3), and takes per algorithm the median over the rounds. Both
# sides read the same URDF files:
#
#   scara  models/scara.urdf (tool and gravity from its <kinodyn> element)
#   ur5    example-robot-data's ur5_robot.urdf, tool tool0
#   panda  example-robot-data's panda.urdf, the arm alone (Pinocchio locks
#          the finger joints at 0; kinodyn --tip-link panda_hand), tool
#          panda_hand_tcp
#
# Prints a table, algorithm x robot: Pinocchio ns per call, kinodyn ns per
# call, the ratio kinodyn / Pinocchio and PASS when it is at most the target
# (default 0.5, i.e. kinodyn at least twice as fast). The Pinocchio figure is
# its fastest configuration: for crba and aba the faster of its LOCAL and
# WORLD conventions in this run (named in the table; both in the
# `pinocchio_local_ns` and `pinocchio_world_ns` fields of --json).
# --json prints {"rounds", "target", "machine", "rows": [...]} instead. See docs/PERFORMANCE.md. Not run by CI.
#
# Exit status: 0 every row passes, 1 some row fails the target, 2 setup
# failed (environment, builds, a benchmark that does not run).
#
# Environment: KINODYN (a kinodyn binary to use instead of building
# target/release/kinodyn), and those of scripts/pinocchio-bench.sh.
set -euo pipefail

die() { echo "bench-compare: $*" >&2; exit 2; }

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
json=0
rounds=3
target=0.5
robots=()
while [[ $# -gt 0 ]]; do
    case $1 in
        --json) json=1 ;;
        --rounds)
            [[ $# -ge 2 && $2 =~ ^[1-9][0-9]*$ ]] || die "--rounds needs a positive integer"
            rounds=$2; shift ;;
        --target)
            [[ $# -ge 2 && $2 =~ ^[0-9]*\.?[0-9]+$ ]] || die "--target needs a positive number"
            target=$2; shift ;;
        --robot)
            [[ $# -ge 2 ]] || die "--robot needs a value"
            case $2 in
                scara | ur5 | panda) robots+=("$2") ;;
                all) robots+=(scara ur5 panda) ;;
                *) die "--robot $2: one of scara, ur5, panda, all" ;;
            esac
            shift ;;
        -h | --help) sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"; exit 0 ;;
        *) die "unknown argument $1 (see --help)" ;;
    esac
    shift
done
[[ ${#robots[@]} -gt 0 ]] || robots=(scara ur5 panda)

# --- setup: Pinocchio's benchmark, kinodyn
setup=$(bash "$repo/scripts/pinocchio-bench.sh" --setup) || die "scripts/pinocchio-bench.sh --setup failed"
pin_bin=$(sed -n 's/^bin=//p' <<<"$setup")
erd=$(sed -n 's/^erd=//p' <<<"$setup")
python=$(sed -n 's/^python=//p' <<<"$setup")
[[ -x $pin_bin && -d $erd && -x $python ]] || die "unexpected output of pinocchio-bench.sh --setup: $setup"

if [[ -n ${KINODYN:-} ]]; then
    kinodyn=$KINODYN
else
    echo "bench-compare: cargo build --release -p kinodyn-cli" >&2
    cargo build -q --release -p kinodyn-cli >&2 || die "cargo build --release -p kinodyn-cli failed"
    kinodyn=${CARGO_TARGET_DIR:-$repo/target}/release/kinodyn
fi
[[ -x $kinodyn ]] || die "$kinodyn is not an executable"
"$kinodyn" bench --help >/dev/null 2>&1 || die "$kinodyn has no 'bench' command (not merged yet?)"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# --- the runs, interleaved per robot
cp /proc/loadavg "$tmp/loadavg.before"
for r in "${robots[@]}"; do
    case $r in
        scara)
            pin_args=("$repo/models/scara.urdf" --name scara)
            kd_args=(--robot "$repo/models/scara.urdf") ;;
        ur5)
            urdf=$erd/robots/ur_description/urdf/ur5_robot.urdf
            pin_args=("$urdf" --name ur5 --tool tool0)
            kd_args=(--robot "$urdf" --tool tool0 --package-path "example-robot-data=$erd") ;;
        panda)
            urdf=$erd/robots/panda_description/urdf/panda.urdf
            pin_args=("$urdf" --name panda --tool panda_hand_tcp
                --lock panda_finger_joint1 --lock panda_finger_joint2)
            kd_args=(--robot "$urdf" --tip-link panda_hand --tool panda_hand_tcp
                --package-path "example-robot-data=$erd") ;;
    esac
    for ((k = 1; k <= rounds; k++)); do
        echo "bench-compare: $r, round $k of $rounds: Pinocchio" >&2
        "$pin_bin" "${pin_args[@]}" >"$tmp/$r.pin.$k.json" || die "Pinocchio's benchmark failed on $r"
        echo "bench-compare: $r, round $k of $rounds: kinodyn" >&2
        "$kinodyn" bench "${kd_args[@]}" --json >"$tmp/$r.kinodyn.$k.json" \
            || die "kinodyn bench failed on $r: $kinodyn bench ${kd_args[*]} --json"
    done
done

# --- medians, table
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n1)
"$python" - "$tmp" "$rounds" "$target" "$json" "$(nproc)" "$cpu" "${robots[@]}" <<'EOF'
import json, statistics, sys

tmp, rounds, target, as_json, nproc, cpu_model = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4] == "1", int(sys.argv[5]), sys.argv[6]
robots = sys.argv[7:]
with open(f"{tmp}/loadavg.before") as f:
    load_before = float(f.read().split()[0])
with open("/proc/loadavg") as f:
    load_after = float(f.read().split()[0])
algorithms = ["fk", "jacobian", "rnea", "crba", "aba"]

def load(robot, side, key):
    values = []
    for k in range(1, rounds + 1):
        with open(f"{tmp}/{robot}.{side}.{k}.json") as f:
            doc = json.load(f)
        if key not in doc:
            sys.exit(f"bench-compare: {side} bench on {robot} has no '{key}': {doc}")
        values.append(float(doc[key]))
    return statistics.median(values), values

rows = []
for alg in algorithms:
    for robot in robots:
        pin_ns, pin_rounds = load(robot, "pin", alg)
        convention = None
        if alg in ("crba", "aba"):
            # Pinocchio's fastest convention for this call in this run
            local_ns, world_ns = pin_ns, load(robot, "pin", alg + "_world")[0]
            if world_ns < local_ns:
                pin_ns, pin_rounds = load(robot, "pin", alg + "_world")
            convention = "WORLD" if world_ns < local_ns else "LOCAL"
        kd_ns, kd_rounds = load(robot, "kinodyn", alg)
        row = {"robot": robot, "algorithm": alg, "pinocchio_ns": pin_ns, "kinodyn_ns": kd_ns,
               "ratio": kd_ns / pin_ns, "pass": kd_ns / pin_ns <= target,
               "pinocchio_rounds_ns": pin_rounds, "kinodyn_rounds_ns": kd_rounds}
        if convention:
            row["pinocchio_convention"] = convention
            row["pinocchio_local_ns"] = local_ns
            row["pinocchio_world_ns"] = world_ns
        # the same Pinocchio runs by the thread's CPU time (not counting time
        # spent waiting for a core: close to the wall clock on an idle machine)
        cpu = []
        for k in range(1, rounds + 1):
            with open(f"{tmp}/{robot}.pin.{k}.json") as f:
                cpu.append(float(json.load(f)["cpu_ns"][alg]))
        row["pinocchio_cpu_ns"] = statistics.median(cpu)
        rows.append(row)

if as_json:
    doc = {"rounds": rounds, "target": target,
           "machine": {"nproc": nproc, "cpu": cpu_model, "loadavg_1min_before": load_before, "loadavg_1min_after": load_after},
           "rows": rows}
    print(json.dumps(doc, indent=1))
else:
    head = ["algorithm", "robot", "Pinocchio ns", "kinodyn ns", "kinodyn/Pinocchio", f"target <= {target:g}"]
    body = [[r["algorithm"] + (f" ({r['pinocchio_convention']})" if "pinocchio_convention" in r else ""),
             r["robot"], f"{r['pinocchio_ns']:.1f}", f"{r['kinodyn_ns']:.1f}",
             f"{r['ratio']:.2f}", "PASS" if r["pass"] else "FAIL"] for r in rows]
    width = [max(len(x[i]) for x in [head] + body) for i in range(len(head))]
    right = [False, False, True, True, True, False]
    def line(cells):
        return "  ".join(c.rjust(w) if rj else c.ljust(w) for c, w, rj in zip(cells, width, right)).rstrip()
    print(line(head))
    print(line(["-" * w for w in width]))
    for b in body:
        print(line(b))
    print(f"\nmedian of {rounds} interleaved rounds per side, wall clock, single thread; {nproc} CPUs, {cpu_model}")
    print(f"load average (1 min) {load_before:g} before, {load_after:g} after"
          + ("  -- a loaded machine: every figure is inflated" if max(load_before, load_after) > nproc - 0.5 else ""))
    print(f"{sum(r['pass'] for r in rows)} of {len(rows)} rows within the target")
sys.exit(0 if all(r["pass"] for r in rows) else 1)
EOF
