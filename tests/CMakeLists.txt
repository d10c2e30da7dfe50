# tests/: the GoogleTest suites, one folder per code folder. Every test executable is made with
# nsr_add_test and each of its tests is registered with CTest, so `ctest` runs them all.
include(GoogleTest)

# ---------------------------------------------------------------------------------------------
# nsr_add_test(name source...)
# ---------------------------------------------------------------------------------------------
# Builds the GoogleTest executable `name` from the sources, linked to GTest::gtest_main, and
# registers its tests with CTest (run from the repository root, so tests can find tests/data/).
# Link the code under test afterwards: target_link_libraries(name PRIVATE nsr_sim).
# Its tests get the labels NSR_TEST_LABELS_<name> lists, and those whose names match the
# regular expression NSR_SLOW_TESTS_<name> also the label slow (below).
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
  if(DEFINED NSR_TEST_LABELS_${name} OR DEFINED NSR_SLOW_TESTS_${name})
    # gtest_discover_tests' PROPERTIES cannot carry a list (LABELS "a;b" keeps only "a"), so a
    # second CTest include file, read after the discovered tests, labels every test it listed
    # in ${name}_TESTS.
    set(labels_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
    set(slow_tests "${NSR_SLOW_TESTS_${name}}")
    if(slow_tests STREQUAL "")
      set(slow_tests "^$")  # none
    endif()
    file(WRITE "${labels_file}"
         "foreach(nsr_test IN LISTS ${name}_TESTS)\n"
         "  set(nsr_labels \"${NSR_TEST_LABELS_${name}}\")\n"
         "  if(nsr_test MATCHES [==[${slow_tests}]==])\n"
         "    list(APPEND nsr_labels slow)\n"
         "  endif()\n"
         "  if(nsr_labels)\n"
         "    set_tests_properties(\"\${nsr_test}\" PROPERTIES LABELS \"\${nsr_labels}\")\n"
         "  endif()\n"
         "endforeach()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_file}")
    if("threads" IN_LIST NSR_TEST_LABELS_${name})
      set_property(GLOBAL APPEND PROPERTY NSR_THREADS_TEST_TARGETS ${name})
    endif()
  endif()
endfunction()

# ---------------------------------------------------------------------------------------------
# Labels (ctest -L LABEL runs only those tests, -LE LABEL all others; ctest --print-labels)
# ---------------------------------------------------------------------------------------------
# threads: the code that runs on several threads (the thread pool, the vector env, the learner's
#          workers and update threads, training interrupted from another thread, sweeps of
#          child processes): scripts/run_sanitizer_tests.sh thread runs these under TSan.
# slow:    the longest tests (learning runs, sweeps and campaigns of real training), which the
#          ASan+UBSan run of CI leaves out (README, "Tests").
# mpi:     runs processes under mpirun.   python: the Python package's pytest files.
set(NSR_TEST_LABELS_rl_thread_pool_test threads)
set(NSR_TEST_LABELS_vector_env_test threads)
set(NSR_TEST_LABELS_rl_trainer_test threads)
set(NSR_TEST_LABELS_rl_ddpg_learner_test threads)
set(NSR_TEST_LABELS_rl_checkpoint_test threads)
set(NSR_TEST_LABELS_rl_training_allocation_test threads)
set(NSR_TEST_LABELS_train_command_test threads)
set(NSR_TEST_LABELS_sweep_test threads)
set(NSR_SLOW_TESTS_rl_trainer_test "^TrainerLearningTest\\.")  # 4-5 min each under ASan here
set(NSR_TEST_LABELS_fetch_reach_learning_test slow)
set(NSR_TEST_LABELS_kill_resume_test slow)
set(NSR_TEST_LABELS_rl_mpi_equivalence_test mpi)

# ---------------------------------------------------------------------------------------------
# Suites (each folder only once it has a CMakeLists.txt)
# ---------------------------------------------------------------------------------------------
foreach(suite IN ITEMS io sim rl experiments render fuzz install)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt")
    add_subdirectory(${suite})
  endif()
endforeach()

# The target nsr_threads_tests builds only the executables of the tests labelled threads (the
# ThreadSanitizer run builds just these: scripts/run_sanitizer_tests.sh thread).
get_property(NSR_THREADS_TEST_TARGETS GLOBAL PROPERTY NSR_THREADS_TEST_TARGETS)
add_custom_target(nsr_threads_tests)
add_dependencies(nsr_threads_tests ${NSR_THREADS_TEST_TARGETS})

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
      SKIP_RETURN_CODE 5
      LABELS python)
  endforeach()
endif()
