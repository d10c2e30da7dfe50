// The startup CPU check (see cpu_check.h). This file is compiled for the baseline x86-64
// (experiments/CMakeLists.txt), whatever NSR_ARCH is, and calls only C library functions: an
// inline C++ library function could be the copy the linker took from a file compiled with
// the wide instructions.

#include "experiments/cpu_check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

namespace nsr::experiments {

namespace {

// __builtin_cpu_supports takes only string literals: one test per name of kRequiredCpuFeatures.
bool cpu_supports(const char* name) {
#define NSR_CPU_FEATURE(feature) \
  if (strcmp(name, feature) == 0) return __builtin_cpu_supports(feature) != 0;
  NSR_CPU_FEATURE("sse3")
  NSR_CPU_FEATURE("ssse3")
  NSR_CPU_FEATURE("sse4.1")
  NSR_CPU_FEATURE("sse4.2")
  NSR_CPU_FEATURE("popcnt")
  NSR_CPU_FEATURE("avx")
  NSR_CPU_FEATURE("avx2")
  NSR_CPU_FEATURE("fma")
  NSR_CPU_FEATURE("f16c")
  NSR_CPU_FEATURE("bmi")
  NSR_CPU_FEATURE("bmi2")
  NSR_CPU_FEATURE("lzcnt")
  NSR_CPU_FEATURE("movbe")
  NSR_CPU_FEATURE("avx512f")
  NSR_CPU_FEATURE("avx512cd")
  NSR_CPU_FEATURE("avx512vl")
  NSR_CPU_FEATURE("avx512bw")
  NSR_CPU_FEATURE("avx512dq")
  NSR_CPU_FEATURE("avx512ifma")
  NSR_CPU_FEATURE("avx512vbmi")
  NSR_CPU_FEATURE("avx512vbmi2")
  NSR_CPU_FEATURE("avx512vnni")
  NSR_CPU_FEATURE("avx512bitalg")
  NSR_CPU_FEATURE("avx512vpopcntdq")
  NSR_CPU_FEATURE("avx512bf16")
  NSR_CPU_FEATURE("avx512fp16")
#undef NSR_CPU_FEATURE
  return false;  // a name this check does not know: count it as missing
}

// Runs before every other constructor of the program (priority 101, the first one not
// reserved), so before any code compiled with the wide instructions.
__attribute__((constructor(101))) void check_cpu_features_at_startup() {
  __builtin_cpu_init();  // the detection, which constructors must start themselves
  const char* missing = first_missing_cpu_feature(kRequiredCpuFeatures, cpu_has_feature);
  if (!missing) return;
  char line[512];
  const int length = missing_cpu_feature_message(missing, line, sizeof line);
  if (write(STDERR_FILENO, line, size_t(length)) < 0) {
    // Nothing else can be told.
  }
  _exit(2);
}

}  // namespace

bool cpu_has_feature(const char* name) {
  const char* hidden = getenv("NSR_TEST_HIDE_CPU_FEATURE");
  if (hidden && strcmp(hidden, name) == 0) return false;
  return cpu_supports(name);
}

const char* first_missing_cpu_feature(const char* const* required,
                                      bool (*has_feature)(const char* name)) {
  for (; *required; ++required)
    if (!has_feature(*required)) return *required;
  return nullptr;
}

int missing_cpu_feature_message(const char* missing, char* buffer, int size) {
  const int length = snprintf(
      buffer, size_t(size),
      "nsr-bullet: this CPU lacks %s, which this build was compiled for (NSR_ARCH=%s); rebuild "
      "for it with cmake -DNSR_ARCH=x86-64-v3 (the portable build) or -DNSR_ARCH=x86-64-v2 on "
      "an older CPU\n",
      missing, kBuildArchitecture);
  return length < 0 ? 0 : (length < size ? length : size - 1);
}

}  // namespace nsr::experiments
