# experiments/: the nsr command-line program. The command logic is the library nsr_cli (one file
# per command under cli/), so the tests can run commands in-process; main.cpp only calls it.

# ---------------------------------------------------------------------------------------------
# nsr_cli: the commands
# ---------------------------------------------------------------------------------------------
add_library(nsr_cli STATIC
  cli/action_file.cpp
  cli/app.cpp
  cli/arguments.cpp
  cli/atomic_output_file.cpp
  cli/demo_command.cpp
  cli/fk_command.cpp
  cli/rollout_command.cpp
)
target_include_directories(nsr_cli PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_features(nsr_cli PUBLIC cxx_std_20)
target_link_libraries(nsr_cli
  PUBLIC nsr_sim Eigen3::Eigen
  PRIVATE CLI11::CLI11
)

# ---------------------------------------------------------------------------------------------
# nsr: the program (build/experiments/nsr)
# ---------------------------------------------------------------------------------------------
add_executable(nsr main.cpp)
target_link_libraries(nsr PRIVATE nsr_cli)
