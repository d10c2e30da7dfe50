# tests/: the GoogleTest suites, one folder per code folder. Every test executable is made with
# nsr_add_test and each of its tests is registered with CTest, so `ctest` runs them all.
include(GoogleTest)

# ---------------------------------------------------------------------------------------------
# nsr_add_test(name source...)
# ---------------------------------------------------------------------------------------------
# Builds the GoogleTest executable `name` from the sources, linked to GTest::gtest_main, and
# registers its tests with CTest (run from the repository root, so tests can find tests/data/).
# Link the code under test afterwards: target_link_libraries(name PRIVATE nsr_sim).
function(nsr_add_test name)
  if(NOT ARGN)
    message(FATAL_ERROR "nsr_add_test(${name}): no source files given")
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  gtest_discover_tests(${name}
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    DISCOVERY_TIMEOUT 60
  )
endfunction()

# ---------------------------------------------------------------------------------------------
# Suites (each folder only once it has a CMakeLists.txt)
# ---------------------------------------------------------------------------------------------
foreach(suite IN ITEMS sim rl experiments render)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt")
    add_subdirectory(${suite})
  endif()
endforeach()
