# rl/: goal-conditioned environments (Fetch Reach, Push, PickAndPlace, Slide), replay with HER,
# DDPG+HER and NSR. Later issues add the sources; until then nsr_rl is an INTERFACE library so
# that other targets can already link it.
add_library(nsr_rl INTERFACE)
target_include_directories(nsr_rl INTERFACE "${PROJECT_SOURCE_DIR}")
target_compile_features(nsr_rl INTERFACE cxx_std_20)
