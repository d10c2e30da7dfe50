# tests/rl/: the suites of the learner, one executable per tests/rl/*_test.cpp (mirroring rl/),
# each linked to nsr_rl and GoogleMock.
file(GLOB NSR_RL_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
foreach(source IN LISTS NSR_RL_TESTS)
  get_filename_component(name "${source}" NAME_WE)
  nsr_add_test(rl_${name} "${source}")
  target_link_libraries(rl_${name} PRIVATE nsr_rl GTest::gmock)
  target_compile_definitions(rl_${name} PRIVATE NSR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
endforeach()
