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
# sweep_test runs the real program as child processes: it needs nsr built and its path.
if(TARGET sweep_test)
  add_dependencies(sweep_test nsr)
  target_compile_definitions(sweep_test PRIVATE NSR_PROGRAM="$<TARGET_FILE:nsr>")
endif()
# reproduce_command_test too: the figure's sweeps start the real program.
if(TARGET reproduce_command_test)
  add_dependencies(reproduce_command_test nsr)
  target_compile_definitions(reproduce_command_test PRIVATE NSR_PROGRAM="$<TARGET_FILE:nsr>")
endif()
# campaign_command_test too: a campaign's sweeps start the real program (and kill it).
if(TARGET campaign_command_test)
  add_dependencies(campaign_command_test nsr)
  target_compile_definitions(campaign_command_test PRIVATE NSR_PROGRAM="$<TARGET_FILE:nsr>")
endif()
# cpu_check_test: the check itself (an object of its own, linked into the test as into nsr),
# and the real program refusing a CPU without an extension of its build.
if(TARGET cpu_check_test)
  target_link_libraries(cpu_check_test PRIVATE nsr_cpu_check)
  add_dependencies(cpu_check_test nsr)
  target_compile_definitions(cpu_check_test PRIVATE NSR_PROGRAM="$<TARGET_FILE:nsr>")
endif()
# kill_resume_test and full_disk_test too: they kill the real program at random moments, or run
# it under a file-size limit or in read-only folders; no_rendering_command_test runs it for its
# refusals.
foreach(name IN ITEMS kill_resume_test full_disk_test no_rendering_command_test)
  if(TARGET ${name})
    add_dependencies(${name} nsr)
    target_compile_definitions(${name} PRIVATE NSR_PROGRAM="$<TARGET_FILE:nsr>")
  endif()
endforeach()
