#!/usr/bin/env bash
# tests/test_counts.sh BUILD_DIR [COUNTS_FILE]
# The number of tests CTest discovers per label against the floor recorded in COUNTS_FILE
# (default tests/test_counts.txt: "label count" lines). A label with fewer tests than recorded,
# or a label recorded but gone, fails (a test executable that stopped listing its tests, a
# discovery filter that matches nothing, a backend silently not built); a label with more, or a
# new one, is printed so the file can be raised in the same commit. build.sh runs it after the
# normal stage; tests/test_counts_catch_a_drop.sh, its negative control, runs it on raised floors.
set -euo pipefail
build=$1
counts=${2:-$(dirname "$0")/test_counts.txt}
declare -A floor
while read -r label n; do
  [[ -z $label || $label == \#* ]] && continue
  floor[$label]=$n
done <"$counts"
bad=0
declare -A seen
for label in $(ctest --test-dir "$build" --print-labels | sed -n 's/^  //p'); do
  n=$(ctest --test-dir "$build" -N -L "^$label\$" | sed -n 's/^Total Tests: //p')
  seen[$label]=1
  if [[ -z ${floor[$label]:-} ]]; then
    echo "test counts: label $label has $n tests and no floor in $counts: add \"$label $n\""
  elif ((n < floor[$label])); then
    echo "test counts: label $label has $n tests, fewer than the $counts floor of ${floor[$label]}" >&2
    bad=1
  elif ((n > floor[$label])); then
    echo "test counts: label $label has $n tests, more than the floor of ${floor[$label]}: raise it in $counts"
  fi
done
for label in "${!floor[@]}"; do
  if [[ -z ${seen[$label]:-} ]]; then
    echo "test counts: label $label (floor ${floor[$label]} in $counts) has no tests at all" >&2
    bad=1
  fi
done
((bad == 0)) && echo "test counts: every label has at least its floor ($counts)"
exit "$bad"
