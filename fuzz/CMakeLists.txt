# fuzz/: libFuzzer harnesses of the parsers that read a user's files and option values, one
# <topic>_fuzzer.cpp each (defining LLVMFuzzerTestOneInput), plus fuzz_support (temporary
# folders, generated seeds). Built with NSR_BUILD_FUZZERS=ON in a clang tree of their own
# (scripts/fuzz.sh builds build-fuzz/ and runs them); tests/fuzz/ builds the same harnesses into
# the normal test suite, where they replay the seeds and the committed regression inputs.

# The harnesses, by topic: every fuzz/<topic>_fuzzer.cpp (tests/fuzz/ globs them too).
file(GLOB NSR_FUZZ_HARNESS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cpp")
set(NSR_FUZZ_HARNESSES "")
foreach(harness_source IN LISTS NSR_FUZZ_HARNESS_SOURCES)
  get_filename_component(harness "${harness_source}" NAME_WE)
  string(REGEX REPLACE "_fuzzer$" "" topic "${harness}")
  list(APPEND NSR_FUZZ_HARNESSES ${topic})
endforeach()

# ---------------------------------------------------------------------------------------------
# nsr_fuzz_parsers: the parsers of experiments/, experiments/cli/ and render/ that the harnesses
# call, without the commands, the rendering and the video code (which the fuzz tree need not
# build). nsr_io, nsr_rl and nsr_sim are linked whole.
# ---------------------------------------------------------------------------------------------
# The commit the build is made from (run_folder records it), as experiments/ generates it.
set(NSR_FUZZ_BUILD_COMMIT_SOURCE "${PROJECT_BINARY_DIR}/experiments/generated/build_commit.cpp")
set_source_files_properties("${NSR_FUZZ_BUILD_COMMIT_SOURCE}" PROPERTIES GENERATED TRUE)
add_library(nsr_fuzz_parsers STATIC
  "${PROJECT_SOURCE_DIR}/experiments/experiment_config.cpp"
  "${PROJECT_SOURCE_DIR}/experiments/progress_log.cpp"
  "${PROJECT_SOURCE_DIR}/experiments/rendering.cpp"
  "${PROJECT_SOURCE_DIR}/experiments/run_folder.cpp"
  "${PROJECT_SOURCE_DIR}/experiments/run_results.cpp"
  "${PROJECT_SOURCE_DIR}/experiments/sweep.cpp"
  "${PROJECT_SOURCE_DIR}/experiments/tensorboard_writer.cpp"
  "${PROJECT_SOURCE_DIR}/experiments/video_cameras.cpp"
  "${PROJECT_SOURCE_DIR}/experiments/cli/action_file.cpp"
  "${PROJECT_SOURCE_DIR}/experiments/cli/arguments.cpp"
  "${PROJECT_SOURCE_DIR}/render/camera.cpp"
  "${NSR_FUZZ_BUILD_COMMIT_SOURCE}"
)
add_dependencies(nsr_fuzz_parsers nsr_build_commit)
target_include_directories(nsr_fuzz_parsers PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_features(nsr_fuzz_parsers PUBLIC cxx_std_20)
target_compile_definitions(nsr_fuzz_parsers PRIVATE NSR_DATA_DIR="${NSR_DATA_DIR}")
# As nsr_experiments defines it (experiments/rendering.h: the sweep planner checks configs).
target_compile_definitions(nsr_fuzz_parsers PUBLIC NSR_WITH_RENDER=$<BOOL:${NSR_WITH_RENDER}>)
target_link_libraries(nsr_fuzz_parsers PUBLIC nsr_io nsr_rl nsr_sim yaml-cpp Eigen3::Eigen)

# ---------------------------------------------------------------------------------------------
# The harnesses: build-fuzz/fuzz/<topic>_fuzzer, linked with libFuzzer's main
# ---------------------------------------------------------------------------------------------
foreach(topic IN LISTS NSR_FUZZ_HARNESSES)
  add_executable(${topic}_fuzzer ${topic}_fuzzer.cpp fuzz_support.cpp)
  target_compile_definitions(${topic}_fuzzer PRIVATE NSR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(${topic}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${topic}_fuzzer PRIVATE nsr_fuzz_parsers)
endforeach()
add_custom_target(nsr_fuzzers)
foreach(topic IN LISTS NSR_FUZZ_HARNESSES)
  add_dependencies(nsr_fuzzers ${topic}_fuzzer)
endforeach()
