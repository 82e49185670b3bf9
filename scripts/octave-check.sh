#!/usr/bin/env bash
# The generated MATLAB code run in GNU Octave: `kinodyn symbolic --format
# matlab` for the PUMA 560's dynamics must give RNEA's torques and the mass
# matrix (test generated::generated_c_python_and_matlab_equal_rnea, which
# skips its MATLAB part when octave-cli is missing; here it is required).
# Installs Debian's octave (apt-get, about 30 s) when missing.
# Exit status: 0 pass, 1 the check failed, 2 setup error.
set -euo pipefail

die() { echo "octave-check: $*" >&2; exit 2; }
cd "$(dirname "${BASH_SOURCE[0]}")/.."

if ! command -v octave-cli >/dev/null; then
    echo "octave-check: octave-cli missing; installing Debian's octave" >&2
    sudo=""
    [[ $(id -u) -eq 0 ]] || sudo="sudo"
    if ! apt-cache show octave >/dev/null 2>&1; then
        $sudo apt-get update || die "apt-get update failed"
    fi
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends octave \
        || die "apt-get install -y octave failed"
    command -v octave-cli >/dev/null || die "octave installed but octave-cli is not on PATH"
fi

KINODYN_REQUIRE_OCTAVE=1 cargo test -q -p kinodyn --test main -- \
    --exact generated::generated_c_python_and_matlab_equal_rnea || exit 1
