# tests/rl/: the suites of the learner, one executable per tests/rl/*_test.cpp (mirroring rl/),
# each linked to nsr_rl and GoogleMock; mpi_equivalence_test only when MPI is found (below).
file(GLOB NSR_RL_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
list(REMOVE_ITEM NSR_RL_TESTS "${CMAKE_CURRENT_SOURCE_DIR}/mpi_equivalence_test.cpp")
foreach(source IN LISTS NSR_RL_TESTS)
  get_filename_component(name "${source}" NAME_WE)
  nsr_add_test(rl_${name} "${source}")
  target_link_libraries(rl_${name} PRIVATE nsr_rl GTest::gmock)
  target_compile_definitions(rl_${name} PRIVATE NSR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
endforeach()

# ---------------------------------------------------------------------------------------------
# MPI equivalence, only when nsr_rl was built with MPI (it then defines NSR_HAVE_MPI=1): the
# program rl_mpi_equivalence_main (no *_test.cpp, so not globbed above) runs a small training
# with one worker per process, and rl_mpi_equivalence_test starts it with
# `mpirun -np 2 --oversubscribe` and compares its parameters with in-process runs of 2 workers.
# ---------------------------------------------------------------------------------------------
get_target_property(NSR_RL_DEFINITIONS nsr_rl INTERFACE_COMPILE_DEFINITIONS)
if("NSR_HAVE_MPI=1" IN_LIST NSR_RL_DEFINITIONS)
  add_executable(rl_mpi_equivalence_main "${CMAKE_CURRENT_SOURCE_DIR}/mpi_equivalence_main.cpp")
  target_link_libraries(rl_mpi_equivalence_main PRIVATE nsr_rl)
  if(MPIEXEC_EXECUTABLE)
    set(NSR_MPIRUN "${MPIEXEC_EXECUTABLE}")
  else()
    set(NSR_MPIRUN "mpirun")  # looked up on the PATH when the test runs
  endif()
  nsr_add_test(rl_mpi_equivalence_test "${CMAKE_CURRENT_SOURCE_DIR}/mpi_equivalence_test.cpp")
  target_link_libraries(rl_mpi_equivalence_test PRIVATE nsr_rl GTest::gmock)
  target_compile_definitions(rl_mpi_equivalence_test PRIVATE
    NSR_MPIRUN="${NSR_MPIRUN}"
    NSR_MPI_EQUIVALENCE_PROGRAM="$<TARGET_FILE:rl_mpi_equivalence_main>")
  add_dependencies(rl_mpi_equivalence_test rl_mpi_equivalence_main)
endif()
