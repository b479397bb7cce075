#!/usr/bin/env bash
# tests/test_counts_catch_a_drop.sh BUILD_DIR: the negative control of tests/test_counts.sh. On a
# copy of the floors raised by 1000, the check must fail and name a label that fell short.
set -euo pipefail
here=$(dirname "$0")
raised=$(mktemp)
trap 'rm -f "$raised"' EXIT
awk '/^[a-z]/ {$2 += 1000} {print}' "$here/test_counts.txt" >"$raised"
if out=$("$here/test_counts.sh" "$1" "$raised" 2>&1); then
  echo "test_counts.sh passed with every floor 1000 above the real counts:"$'\n'"$out" >&2
  exit 1
fi
grep -q "fewer than the $raised floor" <<<"$out" || { echo "test_counts.sh failed without naming a label:"$'\n'"$out" >&2; exit 1; }
echo "test_counts.sh fails on a drop, as it should"
