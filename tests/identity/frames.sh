#!/usr/bin/env bash
# Bit-identity of the frame across a refactor: renders a fixed set of frames with one build, and
# compares two such sets byte for byte.
#
#   tests/identity/frames.sh render BUILD_DIR OUT_DIR   # e.g. the commit before, then after
#   tests/identity/frames.sh compare BASE_DIR NEW_DIR   # exit 1 if any image differs
#
# The set: every backend available here, on each of its platforms x current-gen, next-gen x
# the default scene (dry, 1 frame) and the rain scene of docs/scenes (3 frames, so that the
# simulation's state after several steps is in the image), each as the tone-mapped PNG and the
# linear radiance EXR, at an odd size (half-resolution passes round up).
set -euo pipefail
cd "$(dirname "$0")/../.."
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}

render() {
  local build=$1 out=$2 squall=$1/platforms/squall
  mkdir -p "$out"
  # `squall devices` lists "NAME:" or "NAME (platform P):", then "  available:   yes" or no.
  local configs=() b p
  mapfile -t configs < <("$squall" devices | awk '
    /^[a-z0-9]+( \(platform [a-z]+\))?:$/ { c = $1; sub(/:$/, "", c); p = ""; if (NF == 3) { p = $3; sub(/\):$/, "", p) } }
    /^  available: +yes/ { print c ":" p }')
  ((${#configs[@]})) || { echo "frames.sh: $squall devices lists no available backend" >&2; exit 1; }
  local c tier scene args name ext
  for c in "${configs[@]}"; do
    b=${c%%:*} p=${c#*:}
    for tier in current-gen next-gen; do
      for scene in default rain; do
        args=(--backend "$b" --tier "$tier" --size 481x271)
        [[ -n $p ]] && args+=(--platform "$p")
        if [[ $scene == rain ]]; then args+=(--scene docs/scenes/harbour-rain.toml --frames 3); fi
        name=$b${p:+-$p}-$tier-$scene
        for ext in png exr; do
          "$squall" render "${args[@]}" --out "$out/$name.$ext" >/dev/null
        done
        echo "  $name"
      done
    done
  done
}

compare() {
  local base=$1 new=$2 f n=0 bad=0
  for f in "$base"/*; do
    n=$((n + 1))
    if [[ ! -f $new/${f##*/} ]]; then
      echo "missing in $new: ${f##*/}"; bad=$((bad + 1))
    elif ! cmp -s "$f" "$new/${f##*/}"; then
      # Sets rendered before squall wrote its own EXRs (OpenImageIO put the write time in the
      # header) are compared by pixels, with no tolerance, where OpenImageIO's idiff is installed.
      if [[ $f == *.exr ]] && command -v idiff >/dev/null &&
        idiff -fail 0 -failpercent 0 -warn 0 "$f" "$new/${f##*/}" >/dev/null; then continue; fi
      echo "differs: ${f##*/}"; bad=$((bad + 1))
    fi
  done
  ((n)) || { echo "frames.sh: no images in $base" >&2; exit 1; }
  echo "frames.sh: $((n - bad)) of $n images bit-identical"
  ((bad == 0))
}

case ${1:-} in
  render) render "$2" "$3" ;;
  compare) compare "$2" "$3" ;;
  *) echo "usage: $0 render BUILD_DIR OUT_DIR | compare BASE_DIR NEW_DIR" >&2; exit 2 ;;
esac
