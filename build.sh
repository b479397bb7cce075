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
  libopenimageio-dev openimageio-tools libopenexr-dev libcli11-dev
  libglm-dev libtomlplusplus-dev libtinygltf-dev nlohmann-json3-dev libstb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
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

# lavapipe and the loader look for a runtime dir; headless machines often have none.
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}

build() {  # build DIR [cmake args...]
  local dir=$1
  shift
  cmake -S . -B "$dir" -G Ninja -DSQUALL_WERROR=ON "$@" >/dev/null
  cmake --build "$dir" -j "$jobs"
}

case "$mode" in
  run)
    build build
    build/platforms/squall render   # the harbour town at next-gen on the first backend that runs
    build/platforms/squall devices
    ;;
  test)
    build build
    # Every test runs with the validation layer on and fails if it is missing.
    SQUALL_REQUIRE_VALIDATION=1 ctest --test-dir build --output-on-failure -j "$jobs"
    build build-asan -DSQUALL_SANITIZE=address,undefined -DSQUALL_BENCH=OFF -DCMAKE_BUILD_TYPE=Debug
    # The validation layer and Mesa hold allocations past vkDestroyInstance; LeakSanitizer's
    # suppressions name those libraries (tests/keep_modules.cpp keeps them nameable), so what
    # it reports is squall's own. LeakSanitizer's own tracer now and then dies at exit
    # ("Tracer caught signal 11", while llvmpipe's threads wind down) after a test has passed:
    # a failed test gets one more run, and a real leak or error fails both.
    # symbolize=0: the suppressions match by module, which needs no symbolizer, and GCC 12's
    # in-process symbolizer (libbacktrace) can deadlock at exit while reading the debug links of
    # OpenImageIO's dependencies (an ASan report inside its readlink, seen in a cpu-backend
    # agreement test). Reports then name module+offset: `addr2line -e MODULE OFFSET`.
    # --timeout: a hang fails its test instead of the whole CI run.
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=0 LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp \
      UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 SQUALL_REQUIRE_VALIDATION=1 \
      ctest --test-dir build-asan --output-on-failure -j "$jobs" --repeat until-pass:2 --timeout 900
    # ThreadSanitizer on the cpu backend alone: its worker pool, its tiles rasterized in parallel
    # and its lockstep fibers (annotated for TSan in backends/cpu/runtime/src/execution.cpp) are
    # threads squall owns and TSan sees whole. Vulkan and OpenGL are off in this build: here they
    # run on Mesa's lavapipe and llvmpipe, whose threads are not TSan-instrumented, so TSan sees
    # their accesses without the synchronization around them and reports races inside the driver
    # that squall can neither confirm nor fix. Any report fails its test (halt_on_error), and
    # none is suppressed. The frame tests (label frame) are left out here: each takes minutes
    # under TSan on two cores and runs the code paths the conformance, device and rain tests
    # already cover; `ctest --test-dir build-tsan -L cpu` runs them too.
    build build-tsan -DSQUALL_SANITIZE=thread -DSQUALL_CPU=ON -DSQUALL_VULKAN=OFF -DSQUALL_OPENGL=OFF \
      -DSQUALL_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
    TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 SQUALL_REQUIRE_VALIDATION=1 \
      ctest --test-dir build-tsan -L cpu -LE frame --output-on-failure -j "$jobs" --timeout 900
    ;;
  *)
    echo "usage: ./build.sh run|test" >&2
    exit 2
    ;;
esac
