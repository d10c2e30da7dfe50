# io/: the base library every other may use (nsr_io): the project's one crash-consistent file
# writer (atomic_file_writer). The C and C++ standard libraries and POSIX only, so that rl/
# (Eigen only) may link it as well as sim/, render/ and experiments/.
file(GLOB NSR_IO_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(nsr_io STATIC ${NSR_IO_SOURCES})
target_include_directories(nsr_io PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
target_compile_features(nsr_io PUBLIC cxx_std_20)
