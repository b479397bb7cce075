#!/usr/bin/env bash
# squall's one entry point for a fresh Debian 12 machine (run as root, or with the packages
# already installed):
#   ./build.sh run    install what is missing, build, render the default scene to out/frame.png,
#                     list the devices
#   ./build.sh test   install what is missing, build, run the whole test suite through CTest,
#                     then the same tests again in an ASan/UBSan build, then the cpu backend's
#                     tests in a TSan build
set -euo pipefail
cd "$(dirname "$0")"
mode=${1:-run}
jobs=${SQUALL_JOBS:-$(nproc)}

# Why each package is here: README.md, "Dependencies".
packages=(
  cmake ninja-build g++ ccache pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
  libosmesa6-dev libegl-dev libegl-mesa0 libgl-dev
  glslang-dev glslang-tools spirv-tools spirv-cross libspirv-cross-c-shared-dev
  libopenexr-dev libcli11-dev
  libglm-dev libtomlplusplus-dev libtinygltf-dev nlohmann-json3-dev libstb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libembree-dev openmpi-bin libopenmpi-dev
  gnuplot-nox
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "build.sh: missing Debian packages (run as root to install them): ${missing[*]}" >&2
    exit 1
  fi
  echo "build.sh: installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

packages_seconds=$SECONDS  # apt-get update and install, 0 when everything is there

# lavapipe and the loader look for a runtime dir; headless machines often have none.
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}

build() {  # build DIR [cmake args...] [-- targets...]
  local dir=$1 args=() targets=()
  shift
  while (($#)) && [[ $1 != -- ]]; do args+=("$1"); shift; done
  (($#)) && { shift; targets=("$@"); }
  cmake -S . -B "$dir" -G Ninja -DSQUALL_WERROR=ON "${args[@]}" >/dev/null
  if ((${#targets[@]})); then
    cmake --build "$dir" -j "$jobs" --target "${targets[@]}"
  else
    cmake --build "$dir" -j "$jobs"
  fi
}

# Each stage's wall time, printed at the end (also when a stage fails); the normal stage's
# slowest tests with them, so an issue can see what its tests add.
timings=("$(printf '  %-12s %5d s' packages "$packages_seconds")")
stage_name="" stage_start=0
stage() {  # stage NAME COMMAND...
  stage_name=$1 stage_start=$SECONDS
  shift
  "$@"
  timings+=("$(printf '  %-12s %5d s' "$stage_name" $((SECONDS - stage_start)))")
  stage_name=""
}
report() {
  local rc=$?
  [[ $mode == test ]] || return 0
  echo
  local log=build/ctest.log
  [[ -f $log.part ]] && log=$log.part
  if [[ -f $log ]]; then
    echo "build.sh $mode: the ten slowest tests of the normal stage"
    # awk reads all of sort's output (head would close the pipe early: SIGPIPE, and with pipefail
    # the report, and so build.sh, would exit 141 once the log outgrows the pipe's buffer).
    sed -nE 's/^.*Test +#[0-9]+: ([^ ]+) .* ([0-9]+\.[0-9]+) sec$/\2 \1/p' "$log" | sort -rn |
      awk 'NR <= 10 {printf "  %8.2f s  %s\n", $1, $2}'
  fi
  echo "build.sh $mode: wall time per stage"
  printf '%s\n' "${timings[@]}"
  [[ -n $stage_name ]] && printf '  %-12s %5d s  FAILED (exit %d)\n' "$stage_name" $((SECONDS - stage_start)) "$rc"
  printf '  %-12s %5d s\n' total "$SECONDS"
  ((${#retries[@]})) && printf '%s\n' "${retries[@]}"
  return 0
}
trap report EXIT

# Every test stage: the validation layer required (a test fails if it is missing), a timeout per
# test (a hang fails its test, not the whole run), and no stage may find no tests.
# CTest's output is kept in DIR/ctest.log as well.
ctest_stage() {  # ctest_stage DIR [ctest args...]
  local dir=$1
  shift
  local rc=0
  rm -f "$dir/ctest.log"
  SQUALL_REQUIRE_VALIDATION=1 ctest --test-dir "$dir" --output-on-failure --no-tests=error -j "$jobs" "$@" 2>&1 |
    tee "$dir/ctest.log.part" || rc=$?
  mv "$dir/ctest.log.part" "$dir/ctest.log"
  return "$rc"
}

# LeakSanitizer's own tracer can die at exit ("Tracer caught signal 11", while Mesa's threads
# wind down), after the test has passed. In a fresh-machine tree it did so at every run of
# egl.opengl33.depth_test (same fault address each time), never in 20 runs of it here. Only a
# failed test whose output shows that crash is run again: twice as it was, then once without the
# leak check (ASan and UBSan still on), and each retry is printed with the stage times. Any
# other failure fails the stage at once.
retries=()
asan_tests() {  # asan_tests DIR [ctest args...]
  local dir=$1 attempt failed n name options output
  ctest_stage "$@" && return 0
  for attempt in 1 2 3; do
    failed=$dir/Testing/Temporary/LastTestsFailed.log
    [[ -s $failed ]] || return 1
    while IFS=: read -r n name; do
      # The test's output in CTest's log of the last run, from "I/M Testing: NAME" to its end.
      output=$(awk -v t=" Testing: $name" 'substr($0, length($0) - length(t) + 1) == t {p = 1} p {print} p && /^<end of output>$/ {exit}' \
        "$dir/Testing/Temporary/LastTest.log")
      if [[ -z $output ]]; then
        echo "build.sh: $name failed, and its output is not in $dir/Testing/Temporary/LastTest.log: not retried" >&2
        return 1
      fi
      if ! grep -q "^Tracer caught signal" <<<"$output"; then
        echo "build.sh: $name failed, and not by LeakSanitizer's tracer crash: not retried" >&2
        return 1
      fi
      if ((attempt < 3)); then
        retries+=("  retry $attempt: $name (LeakSanitizer's tracer crashed at exit)")
      else
        retries+=("  retry $attempt: $name without the leak check (the tracer crashed at each of 3 runs)")
      fi
    done <"$failed"
    options=$ASAN_OPTIONS
    ((attempt < 3)) || options=${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}
    echo "build.sh: running again the tests whose LeakSanitizer tracer crashed (retry $attempt of 3)"
    ASAN_OPTIONS=$options SQUALL_REQUIRE_VALIDATION=1 ctest --test-dir "$dir" --output-on-failure --rerun-failed --timeout 900 &&
      return 0
  done
  return 1
}

case "$mode" in
  run)
    build build
    build/platforms/squall render   # the harbour town at next-gen on the first backend that runs
    build/platforms/squall devices
    ;;
  test)
    # What each stage runs and why: README, "Tests and CI".
    rm -f build/ctest.log build/ctest.log.part
    stage build build build
    stage tests ctest_stage build --timeout 600
    # No label may silently lose tests (a discovery filter matching nothing, a backend not built).
    stage test-counts tests/test_counts.sh build
    # ASan/UBSan at -O1 (the ASan documentation's advice for reasonable speed) with line tables
    # only (-g1: file and line in reports, less debug information to compile and link), every test
    # but the cpu backend's next-gen frames (README, "Tests and CI", says why).
    stage asan-build build build-asan -DSQUALL_SANITIZE=address,undefined -DSQUALL_BENCH=OFF -DCMAKE_BUILD_TYPE=Debug \
      "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" "-DCMAKE_C_FLAGS_DEBUG=-O1 -g1"
    # The validation layer and Mesa hold allocations past vkDestroyInstance; LeakSanitizer's
    # suppressions name those libraries (tests/keep_modules.cpp keeps them nameable), so what
    # it reports is squall's own. symbolize=0: the suppressions match by module, which needs no
    # symbolizer, and GCC 12's in-process symbolizer (libbacktrace) can deadlock at exit while
    # reading the debug links of a library's dependencies (an ASan report inside its readlink,
    # seen in a cpu-backend agreement test). Reports then name module+offset:
    # `addr2line -e MODULE OFFSET`.
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=0 LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp \
      UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      stage asan-tests asan_tests build-asan --timeout 900 -E '/cpu_next_gen( |$)'
    # ThreadSanitizer on the cpu backend alone: its worker pool, its tiles rasterized in parallel
    # and its lockstep fibers (annotated for TSan in backends/cpu/runtime/src/execution.cpp) are
    # threads squall owns and TSan sees whole. Vulkan and OpenGL are off in this build: here they
    # run on Mesa's lavapipe and llvmpipe, whose threads are not TSan-instrumented, so TSan sees
    # their accesses without the synchronization around them and reports races inside the driver
    # that squall can neither confirm nor fix. Any report fails its test (halt_on_error), and
    # none is suppressed. Only the executables of the tests it runs are built. The frame tests
    # (label frame) are left out here: each takes minutes under TSan on two cores; TSan sees
    # whole frames through `squall render` on cpu instead, a small frame and two rain frames
    # (tests/cli, labels cli and cpu). squall_amber_tests: the Amber scripts on cpu (label cpu;
    # their shaders compiled at run time into the build tree's cache by amber.cpu.precompile).
    stage tsan-build build build-tsan -DSQUALL_SANITIZE=thread -DSQUALL_CPU=ON -DSQUALL_VULKAN=OFF -DSQUALL_OPENGL=OFF \
      -DSQUALL_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" \
      -- squall_conformance_tests squall_device_tests squall_cpu_tests squall_rain_tests squall_amber_tests squall
    TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
      stage tsan-tests ctest_stage build-tsan -L cpu -LE frame --timeout 900
    ;;
  *)
    echo "usage: ./build.sh run|test" >&2
    exit 2
    ;;
esac
