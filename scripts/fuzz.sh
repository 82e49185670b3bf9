#!/usr/bin/env bash
# Runs the cargo-fuzz targets of fuzz/ for SECONDS each (docs/FUZZING.md).
#
#   bash scripts/fuzz.sh SECONDS [TARGET...]     (default: every target)
#
# Installs cargo-fuzz into .cache/cargo-bin when missing (a one-time cost of
# about 1.5 to 2.5 minutes). Works on a stable toolchain: RUSTC_BOOTSTRAP=1
# unlocks the unstable flags cargo-fuzz passes to rustc, and `--sanitizer
# none` avoids needing a nightly-only sanitizer runtime. Set FUZZ_TOOLCHAIN
# (e.g. `nightly`) to build with another rustup toolchain.
#
# Each target starts from a scratch copy of its seeds, fuzz/work/TARGET
# (fuzz/corpus/TARGET stays as committed). Prints, per target, the seconds it
# ran and libFuzzer's number of executions; exits 1 on any crash, timeout or
# out-of-memory, naming the input that caused it (under fuzz/artifacts/), and
# 2 for bad arguments or a failed setup.
set -euo pipefail
cd "$(dirname "$0")/.."
ALL_TARGETS=(model_file urdf stl values trajectory_csv)

usage() {
    echo "usage: bash scripts/fuzz.sh SECONDS [TARGET...]   (targets: ${ALL_TARGETS[*]})" >&2
    exit 2
}
[ $# -ge 1 ] || usage
secs=$1
shift
[[ "$secs" =~ ^[1-9][0-9]*$ ]] || { echo "error: SECONDS must be a positive whole number, got \"$secs\"" >&2; usage; }
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${ALL_TARGETS[@]}")
for t in "${targets[@]}"; do
    [ -f "fuzz/fuzz_targets/$t.rs" ] || { echo "error: unknown fuzz target \"$t\"" >&2; usage; }
done

root=$PWD
export PATH="$root/.cache/cargo-bin/bin:$PATH"
if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "== installing cargo-fuzz into .cache/cargo-bin" >&2
    start=$(date +%s)
    cargo install cargo-fuzz --locked --root "$root/.cache/cargo-bin" \
        || { echo "error: could not install cargo-fuzz" >&2; exit 2; }
    echo "== cargo-fuzz installed in $(( $(date +%s) - start )) s" >&2
fi

export RUSTC_BOOTSTRAP=1
toolchain=()
[ -z "${FUZZ_TOOLCHAIN:-}" ] || toolchain=("+$FUZZ_TOOLCHAIN")
# -a: debug assertions and overflow checks on, so that an arithmetic overflow
# is a crash too. Build and run take the same flags, so `run` does not rebuild.
flags=(--sanitizer none -a)

start=$(date +%s)
(cd fuzz && cargo "${toolchain[@]}" fuzz build "${flags[@]}") \
    || { echo "error: the fuzz targets did not build" >&2; exit 2; }
echo "== built the fuzz targets in $(( $(date +%s) - start )) s" >&2

failed=0
summary=()
for t in "${targets[@]}"; do
    work="fuzz/work/$t"
    log="fuzz/work/$t.log"
    rm -rf "$work"
    mkdir -p "$work" "fuzz/artifacts/$t"
    cp fuzz/corpus/"$t"/* "$work"/
    echo "== $t: ${secs} s, $(ls "$work" | wc -l) seeds" >&2
    start=$(date +%s)
    status=0
    (cd fuzz && cargo "${toolchain[@]}" fuzz run "${flags[@]}" "$t" "work/$t" -- \
        -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1) \
        >"$log" 2>&1 || status=$?
    ran=$(( $(date +%s) - start ))
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
    [ -n "$runs" ] || runs=$(grep -o 'Done [0-9]* runs' "$log" | tail -1 | grep -o '[0-9]*' || true)
    corpus=$(ls "$work" | wc -l)
    if [ "$status" -eq 0 ]; then
        line="$t: ok, ran ${ran} s, ${runs:-?} executions, corpus ${corpus} inputs"
    else
        failed=1
        input=$(grep -o 'Test unit written to .*' "$log" | tail -1 | sed 's/^Test unit written to //' || true)
        [ -z "$input" ] || [[ "$input" == /* ]] || input="fuzz/${input#./}"
        tail -n 40 "$log" >&2
        line="$t: FAILED (exit $status) after ${ran} s, ${runs:-?} executions; input: ${input:-none written}; log: $log"
    fi
    echo "== $line" >&2
    summary+=("$line")
done

echo "== fuzzing summary (${secs} s per target)"
printf '   %s\n' "${summary[@]}"
exit "$failed"
