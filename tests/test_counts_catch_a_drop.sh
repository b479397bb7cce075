#!/usr/bin/env bash
# tests/test_counts_catch_a_drop.sh: the negative control of tests/test_counts.sh, on counts
# given in a file (no CTest run: see test_counts.sh). Counts equal to the floors pass; the same
# counts against floors raised by one, and with a label gone, must fail and name the label.
set -euo pipefail
here=$(dirname "$0")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
floors=$here/test_counts.txt
grep -E '^[a-z]' "$floors" >"$tmp/counts"
"$here/test_counts.sh" --counts "$tmp/counts" "$floors" >/dev/null ||
  { echo "test_counts.sh fails on counts equal to the floors" >&2; exit 1; }
awk '/^[a-z]/ {$2 += 1} {print}' "$floors" >"$tmp/raised"
if out=$("$here/test_counts.sh" --counts "$tmp/counts" "$tmp/raised" 2>&1); then
  echo "test_counts.sh passed with every floor one above the counts:"$'\n'"$out" >&2
  exit 1
fi
grep -q "fewer than the $tmp/raised floor" <<<"$out" || { echo "no label named:"$'\n'"$out" >&2; exit 1; }
sed 1d "$tmp/counts" >"$tmp/one-gone"
if out=$("$here/test_counts.sh" --counts "$tmp/one-gone" "$floors" 2>&1); then
  echo "test_counts.sh passed with a label gone:"$'\n'"$out" >&2
  exit 1
fi
grep -q "has no tests at all" <<<"$out" || { echo "the gone label is not named:"$'\n'"$out" >&2; exit 1; }
echo "test_counts.sh fails on a drop and on a label gone, as it should"
