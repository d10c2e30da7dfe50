#!/usr/bin/env bash
# The test suite under sanitizers: installs missing Debian packages, builds with NSR_SANITIZE and
# runs ctest with the sanitizers' options and the project's suppression files (third-party code
# only, scripts/sanitizers/). Exits with ctest's exit code.
#
#   bash scripts/run_sanitizer_tests.sh address   # ASan + LSan + UBSan in build-asan/: every test
#   bash scripts/run_sanitizer_tests.sh thread    # TSan in build-tsan/: the threads tests but the slow
#   bash scripts/run_sanitizer_tests.sh address -LE slow   # extra arguments go to ctest (CI's run)
#
# The build is RelWithDebInfo with -O1 -g1 (frame pointers kept) without the Python package (an
# instrumented extension cannot be loaded into Debian's uninstrumented python3) and without the
# benchmarks. A sanitizer report fails the test: the process exits with status 86.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
repository="$(pwd)"

sanitizer="${1:-address}"
if [[ $# -gt 0 ]]; then
  shift
fi
case "${sanitizer}" in
  address)
    build_dir=build-asan
    build_target=all
    default_selection=()  # the whole suite
    ;;
  thread)
    build_dir=build-tsan
    build_target=nsr_threads_tests  # only the executables of those tests
    default_selection=(-L threads -LE slow)
    ;;
  *)
    echo "run_sanitizer_tests: error: unknown sanitizer '${sanitizer}' (address or thread)" >&2
    exit 2
    ;;
esac
# Extra arguments replace the default selection of tests.
if [[ $# -gt 0 ]]; then
  selection=("$@")
else
  selection=("${default_selection[@]}")
fi

# ---------------------------------------------------------------------------------------------
# The sanitizers' run-time options (also for the test discovery the build runs)
# ---------------------------------------------------------------------------------------------
suppressions="${repository}/scripts/sanitizers"
# Every report ends the process with status 86 (never one a test expects from the nsr program).
export ASAN_OPTIONS="halt_on_error=1:exitcode=86:detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:detect_invalid_pointer_pairs=0"
export LSAN_OPTIONS="exitcode=86:suppressions=${suppressions}/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:exitcode=86:print_stacktrace=1:suppressions=${suppressions}/ubsan.supp"
export TSAN_OPTIONS="halt_on_error=1:exitcode=86:second_deadlock_stack=1:suppressions=${suppressions}/tsan.supp"

# ---------------------------------------------------------------------------------------------
# Build and run
# ---------------------------------------------------------------------------------------------
bash scripts/install_dependencies.sh
# -O1 -g1: about half the compile time of RelWithDebInfo's -O2 -g, and line numbers in reports.
cmake -S . -B "${build_dir}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DNSR_SANITIZE="${sanitizer}" \
  -DNSR_BUILD_PYTHON=OFF -DNSR_BUILD_BENCHMARKS=OFF
cmake --build "${build_dir}" -j"$(nproc)" --target "${build_target}"
status=0
ctest --test-dir "${build_dir}" --output-on-failure -j"$(nproc)" --timeout 1500 \
  "${selection[@]}" || status=$?
exit "${status}"
