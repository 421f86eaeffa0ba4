#!/bin/sh
# Regenerates reports/<problem>/ for every problem in problems/ that has a controller section
# or a homotopy section (the seed-2 problems: the homotopy report,
# lib/stabilis/pipeline/homotopy_report.cpp). Run from anywhere after
# a build:  tools/make_reports.sh [OUTPUT_ROOT]   (default: reports/ of this checkout)
# CI regenerates into build/ and compares the numbers (tests/reports/reports_test.cpp).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/reports}
stabilis=${STABILIS:-$root/build/bin/stabilis}
cd "$root"   # the reports name their spec as problems/NAME.yaml
for spec in problems/*.yaml; do
  name=$(basename "$spec" .yaml)
  grep -q -e '^controller:' -e '^homotopy:' "$spec" || continue
  # Exit 1 (design not certified or not verified; homotopy: lambda never reaches 1 or no alpha
  # meets the |u| bound) is a finding the report explains, not an error.
  "$stabilis" report "$spec" -o "$out/$name" > /dev/null || [ $? -eq 1 ]
  echo "report: $out/$name"
done
