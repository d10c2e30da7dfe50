# rl/: the goal-environment interface (goal_env.h) that the learning code programs against;
# issue 4 adds replay with HER, DDPG+HER and NSR. Header-only so far, and Eigen only: nothing in
# rl/ includes Bullet or OpenGL.
add_library(nsr_rl INTERFACE)
target_include_directories(nsr_rl INTERFACE "${PROJECT_SOURCE_DIR}")
target_link_libraries(nsr_rl INTERFACE Eigen3::Eigen)
target_compile_features(nsr_rl INTERFACE cxx_std_20)
