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
foreach(suite IN ITEMS sim rl experiments render install)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt")
    add_subdirectory(${suite})
  endif()
endforeach()

# ---------------------------------------------------------------------------------------------
# The Python package (tests/python, pytest from Debian's python3-pytest), one CTest test per
# file, with the package and the nsr program of this build.
# ---------------------------------------------------------------------------------------------
if(NSR_BUILD_PYTHON)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest, numpy"
                  RESULT_VARIABLE NSR_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(NSR_PYTEST_MISSING)
    message(FATAL_ERROR "tests/python: ${Python3_EXECUTABLE} cannot import pytest and numpy: "
                        "install python3-pytest and python3-numpy (scripts/install_dependencies.sh)")
  endif()
  file(GLOB NSR_PYTHON_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py")
  foreach(test_file ${NSR_PYTHON_TESTS})
    get_filename_component(test_name "${test_file}" NAME_WE)
    add_test(NAME python/${test_name}
             COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${test_file}"
             WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
    # pytest exits with 5 when it collects nothing: test_gymnasium.py without gymnasium.
    set_tests_properties(python/${test_name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${NSR_PYTHON_PATH};NSR_BINARY=$<TARGET_FILE:nsr>"
      SKIP_RETURN_CODE 5)
  endforeach()
endif()
