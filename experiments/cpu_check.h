#pragma once
// The startup check that this CPU has every instruction-set extension the program was compiled
// for (the CMake option NSR_ARCH: "native" compiles for the build machine's CPU, e.g. with
// AVX-512). Started on a CPU without one, a program would die with SIGILL at the first such
// instruction, with no message. Instead, `nsr` (and the Python module) run this check before
// anything else: a constructor of highest priority in cpu_check.cpp, a source compiled for the
// baseline x86-64 whatever NSR_ARCH is. It prints one line naming the missing extension and
// the option to rebuild with, and exits with status 2.

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// What the build needs (required_cpu_features.cpp, compiled with the project's flags)
// ---------------------------------------------------------------------------------------------

// The extensions the compiler was allowed to use for this build, as __builtin_cpu_supports
// names ("avx2", "avx512f", ...), from its predefined macros; ends with nullptr.
extern const char* const kRequiredCpuFeatures[];

// The NSR_ARCH the build was configured with ("native", "x86-64-v3", ...).
extern const char* const kBuildArchitecture;

// ---------------------------------------------------------------------------------------------
// The check (cpu_check.cpp, compiled for the baseline x86-64)
// ---------------------------------------------------------------------------------------------

// Whether this CPU has the extension `name` (a name of kRequiredCpuFeatures). The environment
// variable NSR_TEST_HIDE_CPU_FEATURE, when set to a name, makes that one count as missing: the
// hook by which the tests show the check's failure on a CPU that has everything.
bool cpu_has_feature(const char* name);

// The first of `required` (nullptr-terminated) for which `has_feature` is false; nullptr when
// the CPU has them all.
const char* first_missing_cpu_feature(const char* const* required,
                                      bool (*has_feature)(const char* name));

// Writes the line "nsr-bullet: this CPU lacks <feature>, ..." for `missing` into `buffer` (of
// `size` bytes, always terminated) and returns its length.
int missing_cpu_feature_message(const char* missing, char* buffer, int size);

}  // namespace nsr::experiments
