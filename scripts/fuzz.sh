#!/usr/bin/env bash
# Fuzzes the parsers of a user's files and option values (fuzz/, docs/reliability.md "Fuzzing"):
# builds the libFuzzer harnesses in build-fuzz/ (clang, every library with ASan + UBSan and the
# fuzzer's coverage), makes each harness's seed corpus from the project's own files and writers,
# runs each harness for a bounded time and prints a summary: executions, executions per second,
# corpus size and findings. An input that crashes, hangs, leaks, runs out of memory or trips a
# sanitizer is copied to fuzz/regressions/<harness>/; fix the bug and commit the input (the
# normal test suite replays it: tests/fuzz, fuzz_replay/<harness>).
#
#   bash scripts/fuzz.sh                        # every harness, 60 s each
#   bash scripts/fuzz.sh 300 urdf checkpoint    # those two harnesses, 300 s each
#
# Harnesses: the names of fuzz/<name>_fuzzer.cpp; fuzz/<name>.dict is its dictionary and
# fuzz/<name>.flags its own libFuzzer flags, when there are. The corpora grow in
# build-fuzz/corpus/<name>/ (outside git) from run to run; the seeds are remade in
# build-fuzz/seeds/<name>/ every run.
# Installs clang and its libFuzzer runtime (Debian's clang, libclang-rt-14-dev) when missing.
# Exit status: 0 when no harness found anything, 1 when one did, 2 on a usage error.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
repository="$(pwd)"

# ---------------------------------------------------------------------------------------------
# Arguments
# ---------------------------------------------------------------------------------------------
seconds="${1:-60}"
if [[ $# -gt 0 ]]; then
  shift
fi
if ! [[ "${seconds}" =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz: error: expected the seconds per harness (a positive integer), got '${seconds}'" >&2
  exit 2
fi
all_harnesses=()
for source in fuzz/*_fuzzer.cpp; do
  name="$(basename "${source}" _fuzzer.cpp)"
  all_harnesses+=("${name}")
done
if [[ $# -gt 0 ]]; then
  harnesses=("$@")
else
  harnesses=("${all_harnesses[@]}")
fi
for harness in "${harnesses[@]}"; do
  if [[ ! -f "fuzz/${harness}_fuzzer.cpp" ]]; then
    echo "fuzz: error: unknown harness '${harness}' (known: ${all_harnesses[*]})" >&2
    exit 2
  fi
done

# ---------------------------------------------------------------------------------------------
# The tools: the project's packages, clang and libFuzzer
# ---------------------------------------------------------------------------------------------
bash scripts/install_dependencies.sh
# Whether clang++ links a trivial fuzz target with libFuzzer, ASan and UBSan.
libfuzzer_works() {
  local probe
  probe="$(mktemp -d)"
  printf '%s\n' '#include <cstddef>' '#include <cstdint>' \
    'extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }' \
    > "${probe}/probe.cpp"
  local status=0
  clang++ -fsanitize=fuzzer,address,undefined "${probe}/probe.cpp" -o "${probe}/probe" \
    >/dev/null 2>&1 || status=$?
  rm -rf "${probe}"
  return "${status}"
}
if ! command -v clang++ >/dev/null 2>&1 || ! libfuzzer_works; then
  echo "fuzz: installing clang and its libFuzzer runtime (clang, libclang-rt-14-dev)"
  as_root=()
  if [[ "$(id -u)" -ne 0 ]]; then
    as_root=(sudo)
  fi
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends clang libclang-rt-14-dev
  if ! libfuzzer_works; then
    echo "fuzz: error: clang++ cannot link a libFuzzer target (-fsanitize=fuzzer)" >&2
    exit 1
  fi
fi

# ---------------------------------------------------------------------------------------------
# Build: build-fuzz/, only the libraries the harnesses need (-O1, line tables, asserts on)
# ---------------------------------------------------------------------------------------------
build_dir="${repository}/build-fuzz"
cmake -S . -B "${build_dir}" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" -DNSR_BUILD_FUZZERS=ON \
  -DNSR_BUILD_TESTS=OFF -DNSR_BUILD_PYTHON=OFF -DNSR_BUILD_BENCHMARKS=OFF >/dev/null
targets=()
for harness in "${harnesses[@]}"; do
  targets+=("${harness}_fuzzer")
done
cmake --build "${build_dir}" -j"$(nproc)" --target "${targets[@]}"

# ---------------------------------------------------------------------------------------------
# The sanitizers' options: every report is fatal (libFuzzer then saves the input)
# ---------------------------------------------------------------------------------------------
suppressions="${repository}/scripts/sanitizers"
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
if [[ -s "${suppressions}/lsan.supp" ]]; then
  export LSAN_OPTIONS="suppressions=${suppressions}/lsan.supp:print_suppressions=0"
fi

# ---------------------------------------------------------------------------------------------
# Run each harness
# ---------------------------------------------------------------------------------------------
summary=()
found_any=0
for harness in "${harnesses[@]}"; do
  binary="${build_dir}/fuzz/${harness}_fuzzer"
  seeds="${build_dir}/seeds/${harness}"
  corpus="${build_dir}/corpus/${harness}"
  findings="${build_dir}/findings/${harness}"
  regressions="${repository}/fuzz/regressions/${harness}"
  log="${build_dir}/logs/${harness}.log"
  scratch="$(mktemp -d "/dev/shm/nsr-fuzz-${harness}-XXXXXX" 2>/dev/null || mktemp -d)"
  rm -rf "${seeds}" "${findings}"
  mkdir -p "${seeds}" "${corpus}" "${findings}" "$(dirname "${log}")"

  # The seeds: the harness writes them from the project's files and writers.
  NSR_FUZZ_SCRATCH="${scratch}/seeds" NSR_FUZZ_WRITE_SEEDS="${seeds}" "${binary}" >/dev/null
  inputs=("${corpus}" "${seeds}")
  if [[ -d "${regressions}" ]]; then
    inputs+=("${regressions}")
  fi
  options=(-max_total_time="${seconds}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
           -artifact_prefix="${findings}/")
  if [[ -f "fuzz/${harness}.dict" ]]; then
    options+=(-dict="fuzz/${harness}.dict")
  fi
  # A harness's own libFuzzer flags (fuzz/<harness>.flags: one a line, '#' comments).
  if [[ -f "fuzz/${harness}.flags" ]]; then
    while IFS= read -r flag; do
      if [[ -n "${flag}" && "${flag}" != \#* ]]; then
        options+=("${flag}")
      fi
    done <"fuzz/${harness}.flags"
  fi

  echo "fuzz: ${harness}: ${seconds} s (log: ${log})"
  status=0
  NSR_FUZZ_SCRATCH="${scratch}/run" timeout --kill-after=30 "$((seconds + 300))" \
    "${binary}" "${options[@]}" "${inputs[@]}" >"${log}" 2>&1 || status=$?
  rm -rf "${scratch}"

  executions="$(sed -n 's/^stat::number_of_executed_units: *//p' "${log}" | tail -1)"
  per_second="$(sed -n 's/^stat::average_exec_per_sec: *//p' "${log}" | tail -1)"
  corpus_size="$(find "${corpus}" -type f | wc -l)"
  finding_files=()
  while IFS= read -r -d '' file; do
    finding_files+=("${file}")
  done < <(find "${findings}" -type f -print0)
  if [[ ${#finding_files[@]} -gt 0 ]]; then
    found_any=1
    mkdir -p "${regressions}"
    for file in "${finding_files[@]}"; do
      cp "${file}" "${regressions}/"
    done
    outcome="FOUND ${#finding_files[@]} (exit ${status}; inputs in fuzz/regressions/${harness}/, see ${log})"
  elif [[ ${status} -ne 0 ]]; then
    found_any=1
    outcome="the fuzzer failed (exit ${status}, no input saved; see ${log})"
  else
    outcome="none"
  fi
  summary+=("$(printf '%-20s %12s %10s %8s   %s' "${harness}" "${executions:-?}" \
    "${per_second:-?}" "${corpus_size}" "${outcome}")")
done

# ---------------------------------------------------------------------------------------------
# Summary
# ---------------------------------------------------------------------------------------------
echo
printf '%-20s %12s %10s %8s   %s\n' harness executions "exec/s" corpus findings
for line in "${summary[@]}"; do
  echo "${line}"
done
exit "${found_any}"
