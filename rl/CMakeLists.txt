# rl/: the learner. nsr_goal_env is the goal-environment interface (goal_env.h) that sim/
# implements; nsr_rl is DDPG+HER and NSR built on it. Eigen only: nothing in rl/ includes Bullet
# or OpenGL. Every rl/*.cpp belongs to nsr_rl (one class per header/source pair).
add_library(nsr_goal_env INTERFACE)
target_include_directories(nsr_goal_env INTERFACE "${PROJECT_SOURCE_DIR}")
target_link_libraries(nsr_goal_env INTERFACE Eigen3::Eigen)
target_compile_features(nsr_goal_env INTERFACE cxx_std_20)

file(GLOB NSR_RL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(nsr_rl STATIC ${NSR_RL_SOURCES})
target_include_directories(nsr_rl PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(nsr_rl PUBLIC nsr_goal_env Eigen3::Eigen Threads::Threads)
# Eigen's matrix products get their blocking buffers from the stack up to this size, so a
# training update allocates nothing on the heap.
target_compile_definitions(nsr_rl PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=1048576)
