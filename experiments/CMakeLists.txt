# experiments/: what researchers touch: experiment configs, run folders, logs, statistics and
# plots (the library nsr_experiments, every experiments/*.cpp but main.cpp), and the nsr
# command line (nsr_cli, one file per command under cli/, so the tests can run commands
# in-process; main.cpp only calls it).

# ---------------------------------------------------------------------------------------------
# nsr_experiments: configs, run folders, logs, statistics
# ---------------------------------------------------------------------------------------------
file(GLOB NSR_EXPERIMENTS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM NSR_EXPERIMENTS_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/cpu_check.cpp")
if(NOT NSR_WITH_RENDER)
  # Without render/ (NSR_WITH_RENDER=OFF): no episode videos, but the camera geometry and names
  # of render/camera (Eigen only), which configs (`video_camera`) and the Python package's
  # `camera` are checked against as in a build with rendering.
  list(REMOVE_ITEM NSR_EXPERIMENTS_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/episode_video.cpp")
  list(APPEND NSR_EXPERIMENTS_SOURCES "${PROJECT_SOURCE_DIR}/render/camera.cpp")
endif()
# The commit the build is made from (build_info.h), rewritten at every build when it changed.
set(NSR_BUILD_COMMIT_SOURCE "${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.cpp")
add_custom_target(nsr_build_commit
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${NSR_BUILD_COMMIT_SOURCE}
          -P "${PROJECT_SOURCE_DIR}/cmake/write_build_commit.cmake"
  BYPRODUCTS "${NSR_BUILD_COMMIT_SOURCE}"
  COMMENT "Recording the git commit of the build"
  VERBATIM)
add_library(nsr_experiments STATIC ${NSR_EXPERIMENTS_SOURCES} "${NSR_BUILD_COMMIT_SOURCE}")
add_dependencies(nsr_experiments nsr_build_commit)
set(NSR_BUILD_TYPE_TEXT "${CMAKE_BUILD_TYPE}")
if(NSR_BUILD_TYPE_TEXT STREQUAL "")
  set(NSR_BUILD_TYPE_TEXT "no build type")
endif()
set_source_files_properties("${CMAKE_CURRENT_SOURCE_DIR}/build_info.cpp" PROPERTIES
  COMPILE_DEFINITIONS "NSR_VERSION=\"${PROJECT_VERSION}\";NSR_BUILD_TYPE=\"${NSR_BUILD_TYPE_TEXT}\"")
set_source_files_properties("${CMAKE_CURRENT_SOURCE_DIR}/required_cpu_features.cpp" PROPERTIES
  COMPILE_DEFINITIONS "NSR_ARCH_NAME=\"${NSR_ARCH}\"")
target_include_directories(nsr_experiments PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
target_compile_features(nsr_experiments PUBLIC cxx_std_20)
target_compile_definitions(nsr_experiments PRIVATE NSR_DATA_DIR="${NSR_DATA_DIR}")
# Whether render/ is built (1 or 0, experiments/rendering.h), for every target linked to this.
target_compile_definitions(nsr_experiments PUBLIC NSR_WITH_RENDER=$<BOOL:${NSR_WITH_RENDER}>)
target_link_libraries(nsr_experiments PUBLIC nsr_io nsr_rl nsr_sim ${NSR_RENDER_LIBRARY} yaml-cpp)

# ---------------------------------------------------------------------------------------------
# nsr_cpu_check: the startup check of the CPU's instruction sets (cpu_check.h), compiled for the
# baseline x86-64 (this -march comes after the project's), linked as an object into every
# program and module that must refuse a CPU it was not built for (an object, not an archive
# member, so that its constructor is always linked in)
# ---------------------------------------------------------------------------------------------
add_library(nsr_cpu_check OBJECT cpu_check.cpp)
target_include_directories(nsr_cpu_check PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_features(nsr_cpu_check PUBLIC cxx_std_20)
target_compile_options(nsr_cpu_check PRIVATE -march=x86-64 -mtune=generic)

# ---------------------------------------------------------------------------------------------
# nsr_cli: the commands
# ---------------------------------------------------------------------------------------------
file(GLOB NSR_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
if(NSR_WITH_RENDER)
  list(REMOVE_ITEM NSR_CLI_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/cli/no_rendering_command.cpp")
else()
  # `nsr snapshot` and `nsr render` are listed all the same, and refuse in one line
  # (cli/no_rendering_command.h).
  list(REMOVE_ITEM NSR_CLI_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/cli/snapshot_command.cpp"
       "${CMAKE_CURRENT_SOURCE_DIR}/cli/render_command.cpp")
endif()
add_library(nsr_cli STATIC ${NSR_CLI_SOURCES})
target_include_directories(nsr_cli PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_features(nsr_cli PUBLIC cxx_std_20)
target_compile_definitions(nsr_cli PRIVATE NSR_DATA_DIR="${NSR_DATA_DIR}")
target_link_libraries(nsr_cli
  PUBLIC nsr_experiments nsr_sim ${NSR_RENDER_LIBRARY} Eigen3::Eigen
  PRIVATE CLI11::CLI11
)

# ---------------------------------------------------------------------------------------------
# nsr: the program (build/experiments/nsr)
# ---------------------------------------------------------------------------------------------
add_executable(nsr main.cpp)
target_link_libraries(nsr PRIVATE nsr_cpu_check nsr_cli)
