#!/usr/bin/env bash
# tests/test_counts.sh BUILD_DIR [FLOORS]        counts what CTest discovers in BUILD_DIR, per label
# tests/test_counts.sh --counts COUNTS [FLOORS]  takes the counts from a file ("label count" lines)
# Holds every label to its floor in FLOORS (default tests/test_counts.txt, "label count" lines):
# a label with fewer tests than recorded, or a label recorded but gone, fails (a test executable
# that stopped listing its tests, a discovery filter that matches nothing, a backend silently not
# built); a label with more, or a new one, is printed so the file can be raised in the same
# commit. build.sh runs it after the normal stage; tests/test_counts_catch_a_drop.sh, its
# negative control, runs the comparison on given counts (it must not run CTest itself: `ctest -N`
# rewrites the build's Testing/Temporary/LastTest.log, which the ASan stage's retry reads).
set -euo pipefail
here=$(dirname "$0")
declare -A count floor seen
if [[ $1 == --counts ]]; then
  while read -r label n; do [[ -z $label || $label == \#* ]] || count[$label]=$n; done <"$2"
  shift 2
else
  build=$1
  shift
  for label in $(ctest --test-dir "$build" --print-labels | sed -n 's/^  //p'); do
    count[$label]=$(ctest --test-dir "$build" -N -L "^$label\$" | sed -n 's/^Total Tests: //p')
  done
fi
floors=${1:-$here/test_counts.txt}
while read -r label n; do [[ -z $label || $label == \#* ]] || floor[$label]=$n; done <"$floors"
bad=0
for label in "${!count[@]}"; do
  n=${count[$label]}
  seen[$label]=1
  if [[ -z ${floor[$label]:-} ]]; then
    echo "test counts: label $label has $n tests and no floor in $floors: add \"$label $n\""
  elif ((n < floor[$label])); then
    echo "test counts: label $label has $n tests, fewer than the $floors floor of ${floor[$label]}" >&2
    bad=1
  elif ((n > floor[$label])); then
    echo "test counts: label $label has $n tests, more than the floor of ${floor[$label]}: raise it in $floors"
  fi
done
for label in "${!floor[@]}"; do
  if [[ -z ${seen[$label]:-} ]]; then
    echo "test counts: label $label (floor ${floor[$label]} in $floors) has no tests at all" >&2
    bad=1
  fi
done
((bad == 0)) && echo "test counts: every label has at least its floor ($floors)"
exit "$bad"
