#!/usr/bin/env bash
# meshgrasp setup: installs the Debian packages that are missing, configures and builds (Release),
# then runs what was asked for.
#
#   ./setup.sh run [ARGS...]   set up, build, run the main job on the built-in defaults
#                              (ARGS, if given, replace the default job's arguments)
#   ./setup.sh test            set up, build, run the whole test suite (what .ci/run calls): the
#                              suite, then its fast subset under ASan and UBSan (clang, in
#                              BUILD_DIR-sanitize) and every libFuzzer target for a few seconds
#   ./setup.sh build           set up and build only
#
# Environment: BUILD_DIR (default: build), JOBS (default: number of cores).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

mode="${1:-run}"
[ $# -gt 0 ] && shift
BUILD_DIR="${BUILD_DIR:-build}"
JOBS="${JOBS:-$(nproc)}"

PACKAGES=(
  cmake make g++ pkg-config lld
  libeigen3-dev libassimp-dev nlohmann-json3-dev libcli11-dev
  libbullet-dev libbullet-extras-dev
  libpcl-dev libopencv-dev
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  libgtest-dev libbenchmark-dev clang-format
)
# The test command's sanitizer build and fuzz targets need clang and its runtimes, its Slurm
# test (cli_slurm_test: a one-node cluster on localhost) slurm-wlm and munge, and its browser
# test of the HTML report (cli_report_browser_test) chromium and a font to render text with, and
# the MuJoCo render benchmark (built, not run) libmujoco-dev; the main job needs none of them.
if [ "$mode" = test ]; then
  PACKAGES+=(clang libclang-rt-dev slurm-wlm munge chromium fonts-liberation libmujoco-dev)
fi

# The main job's console shows its progress and its table: in run mode the set-up's own output
# (apt-get, cmake, the compiler) goes to a log, whose tail is printed if a step fails. The test
# and build modes print everything, for CI's log.
setup_log="$BUILD_DIR/setup.log"
mkdir -p "$BUILD_DIR"
: > "$setup_log"
step() {
  if [ "$mode" != run ]; then
    "$@"
    return
  fi
  local status=0
  "$@" >> "$setup_log" 2>&1 || status=$?
  if [ "$status" -ne 0 ]; then
    echo "setup: failed: $* (the end of $setup_log follows)" >&2
    tail -n 40 "$setup_log" >&2
    exit "$status"
  fi
}

missing=()
for package in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} missing packages: ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  step $sudo apt-get update -q
  step $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
    "${missing[@]}"
fi

[ "$mode" = run ] && echo "setup: configuring and building in $BUILD_DIR (log: $setup_log)" >&2
step cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
step cmake --build "$BUILD_DIR" -j "$JOBS"

case "$mode" in
  run)
    if [ $# -gt 0 ]; then
      exec "$BUILD_DIR/bin/meshgrasp" "$@"
    fi
    # The main job on built-in defaults: grasp trials of every object, Table 1 with grasp success,
    # and the HTML report (its path printed last).
    exec "$BUILD_DIR/bin/meshgrasp" bench --report "$BUILD_DIR/report"
    ;;
  test)
    # The Slurm and browser tests skip where slurm-wlm or chromium is missing; here they were
    # installed, so they must run.
    MESHGRASP_REQUIRE_SLURM=1 MESHGRASP_REQUIRE_CHROMIUM=1 ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"
    # The sanitizer subset (`ctest -L sanitize`: the tests that need neither the tool nor more
    # than seconds) under ASan + UBSan, and the fuzz targets, from one clang build.
    sanitize_dir="${BUILD_DIR}-sanitize"
    # -O1 and line tables only: a fifth less compile time than RelWithDebInfo, and stack traces
    # keep their file and line.
    cmake -S . -B "$sanitize_dir" -DCMAKE_BUILD_TYPE=None -DCMAKE_C_COMPILER=clang \
      -DCMAKE_CXX_COMPILER=clang++ "-DCMAKE_C_FLAGS=-O1 -gline-tables-only" \
      "-DCMAKE_CXX_FLAGS=-O1 -gline-tables-only" -DMESHGRASP_SANITIZE=address,undefined \
      -DMESHGRASP_FUZZ=ON -DMESHGRASP_BUILD_BENCHMARKS=OFF
    cmake --build "$sanitize_dir" -j "$JOBS" --target sanitize_tests fuzzers
    ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS="suppressions=$PWD/tests/sanitizer/lsan.supp" \
      UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --test-dir "$sanitize_dir" -L sanitize --output-on-failure -j "$JOBS"
    LSAN_OPTIONS="suppressions=$PWD/tests/sanitizer/lsan.supp" \
      tests/fuzz/run_fuzzers.sh "$sanitize_dir" "$BUILD_DIR"
    ;;
  build)
    ;;
  *)
    echo "usage: ./setup.sh [run [ARGS...]|test|build]" >&2
    exit 2
    ;;
esac
