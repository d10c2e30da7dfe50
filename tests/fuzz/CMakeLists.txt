# tests/fuzz/: the fuzz harnesses of fuzz/ in the normal build. Each fuzz/<topic>_fuzzer.cpp is
# linked with a small main (fuzz_replay_main.cpp) instead of libFuzzer into <topic>_fuzz_replay,
# which runs the harness's seeds and its committed regression inputs (fuzz/regressions/<topic>/)
# through it once: the CTest test fuzz_replay/<topic> (seconds). scripts/fuzz.sh does the
# fuzzing itself, in a clang tree of its own.
file(GLOB NSR_FUZZ_HARNESS_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/fuzz/*_fuzzer.cpp")
foreach(harness_source IN LISTS NSR_FUZZ_HARNESS_SOURCES)
  get_filename_component(harness "${harness_source}" NAME_WE)
  string(REGEX REPLACE "_fuzzer$" "" topic "${harness}")
  add_executable(${topic}_fuzz_replay "${harness_source}"
                 "${PROJECT_SOURCE_DIR}/fuzz/fuzz_support.cpp" fuzz_replay_main.cpp)
  target_compile_definitions(${topic}_fuzz_replay PRIVATE NSR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${topic}_fuzz_replay PRIVATE nsr_cli nsr_experiments)
  add_test(NAME fuzz_replay/${topic}
           COMMAND ${topic}_fuzz_replay "${PROJECT_SOURCE_DIR}/fuzz/regressions/${topic}"
           WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  nsr_label_test(fuzz_replay/${topic} fast)
endforeach()
