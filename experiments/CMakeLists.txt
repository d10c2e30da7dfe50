# experiments/: what researchers touch: experiment configs, run folders, logs, statistics and
# plots (the library nsr_experiments, every experiments/*.cpp but main.cpp), and the nsr
# command line (nsr_cli, one file per command under cli/, so the tests can run commands
# in-process; main.cpp only calls it).

# ---------------------------------------------------------------------------------------------
# nsr_experiments: configs, run folders, logs, statistics
# ---------------------------------------------------------------------------------------------
file(GLOB NSR_EXPERIMENTS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM NSR_EXPERIMENTS_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
add_library(nsr_experiments STATIC ${NSR_EXPERIMENTS_SOURCES})
target_include_directories(nsr_experiments PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_features(nsr_experiments PUBLIC cxx_std_20)
target_compile_definitions(nsr_experiments PRIVATE NSR_DATA_DIR="${NSR_DATA_DIR}")
target_link_libraries(nsr_experiments PUBLIC nsr_rl nsr_sim nsr_render yaml-cpp)

# ---------------------------------------------------------------------------------------------
# nsr_cli: the commands
# ---------------------------------------------------------------------------------------------
file(GLOB NSR_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
add_library(nsr_cli STATIC ${NSR_CLI_SOURCES})
target_include_directories(nsr_cli PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_features(nsr_cli PUBLIC cxx_std_20)
target_compile_definitions(nsr_cli PRIVATE NSR_DATA_DIR="${NSR_DATA_DIR}")
target_link_libraries(nsr_cli
  PUBLIC nsr_experiments nsr_sim nsr_render Eigen3::Eigen
  PRIVATE CLI11::CLI11
)

# ---------------------------------------------------------------------------------------------
# nsr: the program (build/experiments/nsr)
# ---------------------------------------------------------------------------------------------
add_executable(nsr main.cpp)
target_link_libraries(nsr PRIVATE nsr_cli)
