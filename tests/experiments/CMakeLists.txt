# tests/experiments/: the experiment library and the nsr command line (run in-process through
# nsr_cli): one executable per tests/experiments/*_test.cpp, linked to nsr_cli (which brings
# nsr_experiments, nsr_rl and nsr_sim).
file(GLOB NSR_EXPERIMENTS_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
if(NSR_WITH_RENDER)
  # The refusals of a build without rendering (cli/no_rendering_command, not in this build).
  list(REMOVE_ITEM NSR_EXPERIMENTS_TESTS "${CMAKE_CURRENT_SOURCE_DIR}/no_rendering_command_test.cpp")
else()
  # Episode videos and `nsr render`, which a build without rendering does not have (the tests of
  # train_command_test and full_disk_test that make videos or pictures are left out of those
  # files there, by NSR_WITH_RENDER).
  list(REMOVE_ITEM NSR_EXPERIMENTS_TESTS "${CMAKE_CURRENT_SOURCE_DIR}/episode_video_test.cpp"
       "${CMAKE_CURRENT_SOURCE_DIR}/render_command_test.cpp")
endif()
foreach(source IN LISTS NSR_EXPERIMENTS_TESTS)
  get_filename_component(name "${source}" NAME_WE)
  nsr_add_test(${name} "${source}")
  target_link_libraries(${name} PRIVATE nsr_cli GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    NSR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    NSR_PROJECT_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The suites that run the real program as child processes need nsr built and its path:
# sweep_test (a sweep's runs), reproduce_command_test and campaign_command_test (their sweeps
# start and kill the program), cpu_check_test (the program refusing a CPU without an extension
# of its build), kill_resume_test and full_disk_test (the program killed at random moments, or
# run under a file-size limit or in read-only folders), and, without rendering,
# no_rendering_command_test (the program's refusals).
set(NSR_TESTS_OF_THE_PROGRAM sweep_test reproduce_command_test campaign_command_test
                             cpu_check_test kill_resume_test full_disk_test)
if(NOT NSR_WITH_RENDER)
  list(APPEND NSR_TESTS_OF_THE_PROGRAM no_rendering_command_test)
endif()
foreach(name IN LISTS NSR_TESTS_OF_THE_PROGRAM)
  add_dependencies(${name} nsr)
  target_compile_definitions(${name} PRIVATE NSR_PROGRAM="$<TARGET_FILE:nsr>")
endforeach()
# cpu_check_test also links the check itself (an object of its own, linked into it as into nsr).
target_link_libraries(cpu_check_test PRIVATE nsr_cpu_check)
