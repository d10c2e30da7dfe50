# tests/: the GoogleTest suites, one folder per code folder. Every test executable is made with
# nsr_add_test and each of its tests is registered with CTest, so `ctest` runs them all.
include(GoogleTest)

# ---------------------------------------------------------------------------------------------
# Labels and timeouts (ctest -L LABEL runs only those tests, -LE LABEL all others;
# ctest --print-labels lists them)
# ---------------------------------------------------------------------------------------------
# Every test is either
#   fast:   under 10 s in the Release build on the project's 2-core reference machine, or
#   slow:   longer there, or longer than a minute under ASan+UBSan there (learning runs,
#           sweeps and campaigns of real training, the scripted and random policies' 200
#           episodes, the full-disk runs, the install test); CI runs the fast ones under ASan;
# and may also be
#   learning: its assertion is that training learns (a success rate or a return reached);
#   render:   it draws frames or writes PNG or MP4 files (OSMesa, FFmpeg);
#   threads:  it runs code on several threads or processes at once (the thread pool, the
#             vector env, the learner's workers, sweeps of child processes):
#             scripts/run_sanitizer_tests.sh thread runs these under TSan;
#   mpi:      it runs processes under mpirun;   python: a pytest file of the Python package.
# Each test also gets a timeout: NSR_FAST_TEST_TIMEOUT or NSR_SLOW_TEST_TIMEOUT seconds, ten
# times that in a sanitizer build. tests/check_test_registration.py (the test
# test_registration) fails if a registered test lacks either.
set(NSR_TEST_TIMEOUT_SCALE 1)
if(NSR_SANITIZE)
  set(NSR_TEST_TIMEOUT_SCALE 10)
endif()
math(EXPR NSR_FAST_TEST_TIMEOUT "120 * ${NSR_TEST_TIMEOUT_SCALE}")
math(EXPR NSR_SLOW_TEST_TIMEOUT "900 * ${NSR_TEST_TIMEOUT_SCALE}")

# Labels of whole executables: NSR_TEST_LABELS_<executable>.
set(NSR_TEST_LABELS_rl_thread_pool_test threads)
set(NSR_TEST_LABELS_vector_env_test threads)
set(NSR_TEST_LABELS_rl_trainer_test threads)
set(NSR_TEST_LABELS_rl_ddpg_learner_test threads)
set(NSR_TEST_LABELS_rl_checkpoint_test threads)
set(NSR_TEST_LABELS_rl_training_allocation_test threads)
set(NSR_TEST_LABELS_train_command_test threads)
set(NSR_TEST_LABELS_sweep_test threads)
set(NSR_TEST_LABELS_fetch_reach_learning_test slow learning)
set(NSR_TEST_LABELS_kill_resume_test slow threads)
set(NSR_TEST_LABELS_rl_mpi_equivalence_test mpi)
set(NSR_TEST_LABELS_episode_video_test render)
set(NSR_TEST_LABELS_render_command_test render)
foreach(render_test IN ITEMS scene_renderer_test snapshot_command_test video_encoder_test
                             bitmap_font_test caption_test antialiasing_test shared_library_test
                             osmesa_library_test ffmpeg_library_test)
  set(NSR_TEST_LABELS_${render_test} render)
endforeach()

# Labels of some tests of an executable: NSR_<LABEL>_TESTS_<executable>, a regular expression
# over the test names (slow, learning and render).
set(NSR_SLOW_TESTS_rl_trainer_test "^TrainerLearningTest\\.")  # 4-5 min each under ASan
set(NSR_LEARNING_TESTS_rl_trainer_test "^TrainerLearningTest\\.")
set(NSR_SLOW_TESTS_campaign_command_test
    "^CampaignCommandTest\\.(KilledCampaignResumesAndCollectsExactlyTheFinishedRuns|RunsInResultsFromThisSimulatorAreNotRunAgain)$")
set(NSR_SLOW_TESTS_plot_command_test
    "^PlotCommandTest\\.(FiguresAreDeterministic|RunDirsMayBeSeedFoldersOrParents)$")
set(NSR_SLOW_TESTS_sweep_test
    "^SweepTest\\.(KilledSweepSkipsFinishedRunsAndResumesTheOtherFromItsCheckpoint|InterruptIsPassedOnToTheRunsWhichCheckpointAndStop|SweepKilledWithSigkillStopsItsRunAtACheckpoint)$")
set(NSR_SLOW_TESTS_scripted_policies_test  # 200 episodes each; 1.5-6 min each under ASan
    "^(ScriptedPoliciesTest\\.[A-Za-z]+PolicySolves|ScriptedPoliciesTest\\.PickAndPlaceScriptSolves|ScriptedPoliciesTest\\.SlidePolicyBeatsRandom|AllTasks/RandomActionsTest\\.)")
set(NSR_SLOW_TESTS_reproduce_command_test "^ReproduceCommand\\.Figure3SmokeTableMatchesTheRuns$")
set(NSR_SLOW_TESTS_full_disk_test "^FullDiskTest\\.")  # training runs: 1.3-1.7 min each under ASan
set(NSR_RENDER_TESTS_full_disk_test "^FullDiskTest\\.(TrainingVideo|Png|Mp4)")
set(NSR_RENDER_TESTS_train_command_test
    "^TrainCommandTest\\.(EvaluationVideos|RenderOfARunFolderIsItsPolicysEpisode)")

# ---------------------------------------------------------------------------------------------
# nsr_add_test(name source...)
# ---------------------------------------------------------------------------------------------
# Builds the GoogleTest executable `name` from the sources, linked to GTest::gtest_main, and
# registers its tests with CTest (run from the repository root, so tests can find tests/data/).
# Link the code under test afterwards: target_link_libraries(name PRIVATE nsr_sim).
# Its tests get the labels and timeouts above.
function(nsr_add_test name)
  if(NOT ARGN)
    message(FATAL_ERROR "nsr_add_test(${name}): no source files given")
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  # How much slower than the Release build a test may expect its code to run (waits for child
  # processes scale with it).
  target_compile_definitions(${name} PRIVATE NSR_TEST_TIME_SCALE=${NSR_TEST_TIMEOUT_SCALE})
  math(EXPR discovery_timeout "60 * ${NSR_TEST_TIMEOUT_SCALE}")
  gtest_discover_tests(${name}
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    DISCOVERY_TIMEOUT ${discovery_timeout}
  )
  # gtest_discover_tests' PROPERTIES cannot carry a list (LABELS "a;b" keeps only "a"), so a
  # second CTest include file, read after the discovered tests, labels every test listed in
  # ${name}_TESTS and gives it its timeout.
  string(CONCAT code "foreach(nsr_test IN LISTS ${name}_TESTS)\n"
              "  set(nsr_labels \"${NSR_TEST_LABELS_${name}}\")\n")
  foreach(label IN ITEMS slow learning render)
    string(TOUPPER "${label}" label_upper)
    if(DEFINED NSR_${label_upper}_TESTS_${name})
      string(APPEND code
             "  if(nsr_test MATCHES [==[${NSR_${label_upper}_TESTS_${name}}]==])\n"
             "    list(APPEND nsr_labels ${label})\n"
             "  endif()\n")
    endif()
  endforeach()
  string(APPEND code
         "  list(FIND nsr_labels slow nsr_slow)\n"  # (CTest files run without IN_LIST)
         "  if(nsr_slow GREATER -1)\n"
         "    set(nsr_timeout ${NSR_SLOW_TEST_TIMEOUT})\n"
         "  else()\n"
         "    list(APPEND nsr_labels fast)\n"
         "    set(nsr_timeout ${NSR_FAST_TEST_TIMEOUT})\n"
         "  endif()\n"
         "  set_tests_properties(\"\${nsr_test}\" PROPERTIES LABELS \"\${nsr_labels}\"\n"
         "                       TIMEOUT \${nsr_timeout})\n"
         "endforeach()\n")
  set(labels_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  file(WRITE "${labels_file}" "${code}")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_file}")
  if("threads" IN_LIST NSR_TEST_LABELS_${name})
    set_property(GLOBAL APPEND PROPERTY NSR_THREADS_TEST_TARGETS ${name})
  endif()
endfunction()

# nsr_label_test(test label...): the labels and the timeout of a test registered with add_test
# (fast or slow among the labels).
function(nsr_label_test test)
  if("slow" IN_LIST ARGN)
    set(timeout ${NSR_SLOW_TEST_TIMEOUT})
  elseif("fast" IN_LIST ARGN)
    set(timeout ${NSR_FAST_TEST_TIMEOUT})
  else()
    message(FATAL_ERROR "nsr_label_test(${test}): label it fast or slow")
  endif()
  set_tests_properties(${test} PROPERTIES LABELS "${ARGN}" TIMEOUT ${timeout})
endfunction()

# ---------------------------------------------------------------------------------------------
# Suites, one per code folder; tests/render/ only where render/ is built (NSR_WITH_RENDER)
# ---------------------------------------------------------------------------------------------
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(rl)
add_subdirectory(experiments)
if(NSR_WITH_RENDER)
  add_subdirectory(render)
endif()
add_subdirectory(fuzz)
add_subdirectory(install)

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
    # NSR_WITH_RENDER (ON or OFF): which of the render() tests apply (tests/python/conftest.py).
    set_tests_properties(python/${test_name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${NSR_PYTHON_PATH};NSR_BINARY=$<TARGET_FILE:nsr>;NSR_WITH_RENDER=$<IF:$<BOOL:${NSR_WITH_RENDER}>,ON,OFF>"
      SKIP_RETURN_CODE 5)
    if(test_name STREQUAL "test_policy")  # trains a policy: about 20 s
      nsr_label_test(python/${test_name} python slow)
    else()
      nsr_label_test(python/${test_name} python fast)
    endif()
  endforeach()
endif()

# ---------------------------------------------------------------------------------------------
# The tree's own checks: the C++ follows .clang-format (scripts/check_format.sh), and every
# registered test has a fast or slow label and a timeout (tests/check_test_registration.py).
# ---------------------------------------------------------------------------------------------
add_test(NAME clang_format COMMAND bash "${PROJECT_SOURCE_DIR}/scripts/check_format.sh"
         WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
nsr_label_test(clang_format fast)
if(NOT Python3_EXECUTABLE)  # a build without the Python package (python/ finds it otherwise)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
endif()
add_test(NAME test_registration
         COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/check_test_registration.py"
                 "${PROJECT_BINARY_DIR}" "${CMAKE_CTEST_COMMAND}")
nsr_label_test(test_registration fast)
