#!/usr/bin/env bash
# The main job: the paper's comparison. Flies the Octorotor and the Dodecarotor along the common
# four-phase route under the same controller, scores the four metrics, and compares the two runs.
# Usage: tools/run_paper_comparison.sh [OUT_DIR] [BUILD_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$here/runs/paper_comparison}"
build="${2:-$here/build}"
bin="$build/bin/evtolsim"
[ -x "$bin" ] || { echo "run_paper_comparison: $bin not built; run tools/setup.sh first" >&2; exit 2; }
mkdir -p "$out"
for v in octorotor dodecarotor; do
  "$bin" run "$here/scenarios/${v}_route.yaml" --out "$out/$v" --force
done
"$bin" compare "$out/octorotor" "$out/dodecarotor" --out "$out/compare"
echo
echo "Report: $out/compare/report.md  (per-run reports: $out/<vehicle>/report.md, plots under plots/)"
echo
# Headline table: the first table of the comparison report.
awk '/^\|/{p=1; print; next} p{exit}' "$out/compare/report.md"
