# nsr-bullet: the Fetch manipulation benchmark in Bullet, with DDPG+HER and NSR.
cmake_minimum_required(VERSION 3.20)
project(nsr_bullet VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------------------------
# Build settings
# ---------------------------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra)
# The instruction set the code is compiled for (-march): "native", this machine's CPU (the
# default: the learner's matrix products run at AVX-512 speed only so), or a portable x86-64
# level for binaries that run elsewhere, e.g. on a cluster's older nodes: x86-64-v3 (AVX2 and
# FMA, Intel Haswell / AMD Excavator and later: the portable build the README describes),
# x86-64-v2 (SSE4.2) or x86-64 (SSE2). A program started on a CPU without an extension it was
# built for says so in one line and exits 2 (experiments/cpu_check.h).
set(NSR_ARCH "native" CACHE STRING "Instruction set: native, x86-64-v4, x86-64-v3, x86-64-v2 or x86-64")
set_property(CACHE NSR_ARCH PROPERTY STRINGS native x86-64-v4 x86-64-v3 x86-64-v2 x86-64)
if(NOT NSR_ARCH MATCHES "^(native|x86-64|x86-64-v2|x86-64-v3|x86-64-v4)$")
  message(FATAL_ERROR "NSR_ARCH=${NSR_ARCH}: use native, x86-64-v4, x86-64-v3, x86-64-v2 or x86-64")
endif()
set(NSR_NATIVE_ARCH OFF)
if(NSR_ARCH STREQUAL "native")
  set(NSR_NATIVE_ARCH ON)
endif()
add_compile_options(-march=${NSR_ARCH})
if(NOT NSR_ARCH MATCHES "^x86-64(-v2)?$")
  # Keep Eigen's objects 16-byte aligned as without AVX: Bullet allocates its constraint classes
  # (ours derive from them) 16-byte aligned, and sim/ and rl/ pass Eigen vectors to each other.
  # Eigen still uses the wide instructions, with unaligned loads.
  add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)
  # GCC 12 reports false "may be used uninitialized" and "array subscript outside bounds"
  # warnings inside its own AVX-512 intrinsic headers (avx512fintrin.h) on Eigen's small fixed
  # size vectors, in code paths that never run for them.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized -Wno-array-bounds)
  endif()
endif()

option(NSR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(NSR_BUILD_PYTHON "Build the nsr_bullet Python package (python/, needs python3-pybind11)" ON)
if(NSR_BUILD_PYTHON)
  # The libraries are linked into the Python extension, a shared object. Without semantic
  # interposition (GCC's default for -fPIC allows it) calls within a library stay direct.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-semantic-interposition)
  endif()
endif()
option(NSR_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# Rendering: render/ (off-screen OpenGL with OSMesa, MP4 videos with FFmpeg, PNGs with libpng)
# and what uses it: `nsr snapshot`, `nsr render`, training's evaluation videos and the Python
# package's render(). OFF builds and tests everything else without those libraries (e.g. for
# training on a headless cluster); the features that need rendering then refuse in one line
# (experiments/rendering.h).
option(NSR_WITH_RENDER "Build render/ and the pictures and videos (needs OSMesa, FFmpeg, libpng)" ON)

# Sanitizer builds (scripts/run_sanitizer_tests.sh, docs/reliability.md "Sanitizers"):
# "address" is AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer, undefined
# behaviour fatal; "thread" is ThreadSanitizer. Every target, tests and programs included.
set(NSR_SANITIZE "" CACHE STRING "Sanitizers to build with: address (ASan+UBSan), thread (TSan) or empty")
set_property(CACHE NSR_SANITIZE PROPERTY STRINGS "" address thread)
if(NSR_SANITIZE STREQUAL "address")
  set(NSR_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined)
elseif(NSR_SANITIZE STREQUAL "thread")
  set(NSR_SANITIZER_FLAGS -fsanitize=thread)
elseif(NOT NSR_SANITIZE STREQUAL "")
  message(FATAL_ERROR "NSR_SANITIZE=${NSR_SANITIZE}: use address, thread or leave it empty")
endif()
if(NSR_SANITIZER_FLAGS)
  add_compile_options(${NSR_SANITIZER_FLAGS} -fno-omit-frame-pointer)
  add_link_options(${NSR_SANITIZER_FLAGS})
  # With the sanitizers' instrumentation GCC 12 reports the same false warnings inside its
  # AVX-512 headers (avx512fintrin.h, `__Y` of _mm512_undefined_ps) as -Wuninitialized.
  if(NOT NSR_ARCH MATCHES "^x86-64(-v2)?$" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-uninitialized)
  endif()
endif()

# libFuzzer harnesses of the file and option parsers (fuzz/, scripts/fuzz.sh; docs/reliability.md
# "Fuzzing"): clang only, in a tree of their own (build-fuzz/). Every library is built with the
# fuzzer's coverage instrumentation and ASan+UBSan (undefined behaviour fatal).
option(NSR_BUILD_FUZZERS "Build the libFuzzer harnesses of fuzz/ (clang, ASan+UBSan)" OFF)
if(NSR_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "NSR_BUILD_FUZZERS needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT NSR_SANITIZE STREQUAL "")
    message(FATAL_ERROR "NSR_BUILD_FUZZERS brings its own sanitizers: leave NSR_SANITIZE empty")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Where the robot description and meshes live; compiled into the binaries as the default.
set(NSR_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}" CACHE PATH "Folder holding robots/ and meshes/")

# ---------------------------------------------------------------------------------------------
# Dependencies (all Debian 12 packages; see scripts/install_dependencies.sh); render/ finds its
# own (OSMesa, FFmpeg, libpng), only with NSR_WITH_RENDER
# ---------------------------------------------------------------------------------------------
find_package(PkgConfig REQUIRED)
# Bullet in double precision: the -float64 libraries of libbullet-dev.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# libccd (double precision): MuJoCo's MPR collision of the Slide puck with the table.
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# ---------------------------------------------------------------------------------------------
# Libraries and programs, one library per code folder
# ---------------------------------------------------------------------------------------------
add_subdirectory(io)
add_subdirectory(rl)
add_subdirectory(sim)
# NSR_RENDER_LIBRARY: render/'s library where it is built, for the libraries that link it.
if(NSR_WITH_RENDER)
  add_subdirectory(render)
  set(NSR_RENDER_LIBRARY nsr_render)
else()
  message(STATUS "render/: not built (NSR_WITH_RENDER=OFF): no pictures or videos")
  set(NSR_RENDER_LIBRARY "")
endif()
add_subdirectory(experiments)
if(NSR_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# `cmake --install` and `cpack` (cmake/install.cmake).
include(cmake/install.cmake)

if(NSR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(NSR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(NSR_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
