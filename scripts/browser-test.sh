#!/usr/bin/env bash
# Headless-browser test of a kinodyn viewer page.
#
#   scripts/browser-test.sh VIEWER.html TRAJECTORY_CSV OUTDIR
#
# Opens VIEWER.html from file:// in Debian's chromium (through playwright-core,
# no browser download), checks that the 3D view draws, moves the time slider
# and compares the joint values shown with TRAJECTORY_CSV linearly
# interpolated at the slider's time (1e-6 SI), and writes the screenshots
# OUTDIR/viewer-t0.png and OUTDIR/viewer-mid.png. Installs chromium (apt-get)
# and playwright-core (npm, into .cache/browser-test) when they are missing.
# Exit status: 0 pass, 1 a check failed, 2 usage or setup error.
#
# Environment: CHROMIUM (default /usr/bin/chromium), BROWSER_TEST_CACHE
# (default <repo>/.cache/browser-test), BROWSER_TEST_TIMEOUT (s, default 120).
set -euo pipefail

die() { echo "browser-test: $*" >&2; exit 2; }

[[ $# -eq 3 ]] || die "usage: $0 VIEWER.html TRAJECTORY_CSV OUTDIR"
html=$1 csv=$2 outdir=$3
[[ -f $html ]] || die "viewer page not found: $html"
[[ -f $csv ]] || die "trajectory CSV not found: $csv"
mkdir -p "$outdir" || die "cannot create $outdir"

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
chromium=${CHROMIUM:-/usr/bin/chromium}
cache=${BROWSER_TEST_CACHE:-$repo/.cache/browser-test}
timeout_s=${BROWSER_TEST_TIMEOUT:-120}
playwright_version=1.66.0

command -v node >/dev/null || die "node is not installed (apt-get install -y nodejs npm)"

if [[ ! -x $chromium ]]; then
    echo "browser-test: $chromium missing; installing Debian's chromium" >&2
    sudo=""
    [[ $(id -u) -eq 0 ]] || sudo="sudo"
    if ! apt-cache show chromium >/dev/null 2>&1; then
        $sudo apt-get update || die "apt-get update failed"
    fi
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y chromium \
        || die "apt-get install -y chromium failed"
    [[ -x $chromium ]] || die "chromium installed but $chromium is not there (set CHROMIUM)"
fi

if [[ ! -f $cache/node_modules/playwright-core/package.json ]]; then
    command -v npm >/dev/null || die "npm is not installed (apt-get install -y npm)"
    echo "browser-test: installing playwright-core@$playwright_version into $cache" >&2
    mkdir -p "$cache"
    PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm install --prefix "$cache" --no-audit --no-fund \
        --no-save --loglevel=error "playwright-core@$playwright_version" >&2 \
        || die "npm install playwright-core failed"
fi

status=0
BROWSER_TEST_NODE_MODULES=$cache/node_modules CHROMIUM=$chromium \
    timeout --kill-after=10 "$timeout_s" \
    node "$repo/scripts/browser-test.mjs" "$html" "$csv" "$outdir" || status=$?
if [[ $status -eq 124 || $status -eq 137 ]]; then
    echo "browser-test: FAILED: timed out after ${timeout_s}s" >&2
    exit 1
fi
exit "$status"
