# rl/: the learner. nsr_goal_env is the goal-environment interface (goal_env.h) that sim/
# implements; nsr_rl is DDPG+HER and NSR built on it. Eigen only: nothing in rl/ includes Bullet
# or OpenGL (checkpoints are written with nsr_io's writer, which needs only the C library). Every rl/*.cpp belongs to nsr_rl (one class per header/source pair); the MPI ones
# (mpi_session, mpi_reducer) only when MPI is found (below).
add_library(nsr_goal_env INTERFACE)
target_include_directories(nsr_goal_env INTERFACE "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
target_link_libraries(nsr_goal_env INTERFACE Eigen3::Eigen)
target_compile_features(nsr_goal_env INTERFACE cxx_std_20)

file(GLOB NSR_RL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
set(NSR_RL_MPI_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/mpi_session.cpp"
                       "${CMAKE_CURRENT_SOURCE_DIR}/mpi_reducer.cpp"
                       "${CMAKE_CURRENT_SOURCE_DIR}/mpi_error.cpp")
list(REMOVE_ITEM NSR_RL_SOURCES ${NSR_RL_MPI_SOURCES})
add_library(nsr_rl STATIC ${NSR_RL_SOURCES})
target_include_directories(nsr_rl PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
target_link_libraries(nsr_rl PUBLIC nsr_goal_env Eigen3::Eigen Threads::Threads PRIVATE nsr_io)
# Eigen's matrix products get their blocking buffers from the stack up to this size, so a
# training update allocates nothing on the heap.
target_compile_definitions(nsr_rl PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=1048576)

# ---------------------------------------------------------------------------------------------
# MPI (optional: libopenmpi-dev): runs over several processes (rl/mpi_reducer). Found, nsr_rl
# gets the two MPI sources, links MPI's C API and defines NSR_HAVE_MPI=1 for its users (tests/rl
# adds the MPI equivalence test only then); not found, nsr_rl builds without them.
# ---------------------------------------------------------------------------------------------
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only, not the deprecated MPI-2 C++ bindings
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_sources(nsr_rl PRIVATE ${NSR_RL_MPI_SOURCES})
  target_link_libraries(nsr_rl PUBLIC MPI::MPI_CXX)
  target_compile_definitions(nsr_rl PUBLIC NSR_HAVE_MPI=1)
else()
  message(STATUS "nsr_rl: MPI not found, building without rl/mpi_reducer (libopenmpi-dev)")
endif()
