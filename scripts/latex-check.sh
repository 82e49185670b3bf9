#!/usr/bin/env bash
# The LaTeX of `kinodyn symbolic --format latex` typeset by KaTeX (npm,
# installed into .cache/latex-check when missing): the SCARA's FK, Jacobians
# and dynamics, the PUMA 560's with symbolic parameters, and a SCARA whose
# twist is no multiple of 15 degrees (a symbolic constant angle).
# Exit status: 0 pass, 1 a formula does not typeset, 2 setup error.
set -euo pipefail

die() { echo "latex-check: $*" >&2; exit 2; }
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
cache=${LATEX_CHECK_CACHE:-$repo/.cache/latex-check}
katex_version=0.16.22

command -v node >/dev/null || die "node is not installed"
if [[ ! -f $cache/node_modules/katex/package.json ]]; then
    command -v npm >/dev/null || die "npm is not installed"
    echo "latex-check: installing katex@$katex_version into $cache" >&2
    mkdir -p "$cache"
    npm install --prefix "$cache" --no-audit --no-fund "katex@$katex_version" >&2 \
        || die "npm install katex failed"
fi

out=$repo/target/latex-check
mkdir -p "$out"
cargo build -q -p kinodyn-cli || die "cannot build kinodyn"
# wherever the build goes (CARGO_TARGET_DIR)
kinodyn() { cargo run -q -p kinodyn-cli -- "$@"; }
sed '0,/alpha = "0 deg"/s//alpha = "37.5 deg"/' models/scara.toml > "$out/twisted.toml"
files=()
for what in fk jacobian dynamics; do
    kinodyn symbolic --robot scara --what "$what" --format latex --out "$out/scara-$what.tex" --force >/dev/null
    files+=("$out/scara-$what.tex")
done
kinodyn symbolic --robot puma560 --what dynamics --symbolic-params --format latex \
    --out "$out/puma560-dynamics.tex" --force >/dev/null
files+=("$out/puma560-dynamics.tex")
kinodyn symbolic --robot stanford --what jacobian --format latex --out "$out/stanford-jacobian.tex" --force >/dev/null
files+=("$out/stanford-jacobian.tex")
kinodyn symbolic --robot "$out/twisted.toml" --what fk --format latex --out "$out/twisted-fk.tex" --force >/dev/null
files+=("$out/twisted-fk.tex")
node scripts/latex-check.js "$cache" "${files[@]}" || exit 1
