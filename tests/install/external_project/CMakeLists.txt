# A project of one's own that uses an installed nsr-bullet (tests/install/install_test.sh
# configures it with CMAKE_PREFIX_PATH=<prefix>): find_package, link nsr_bullet::sim, step
# FetchPush.
cmake_minimum_required(VERSION 3.20)
project(nsr_bullet_external_project LANGUAGES CXX)

find_package(nsr_bullet 0.1 REQUIRED)

add_executable(step_fetch_push step_fetch_push.cpp)
target_link_libraries(step_fetch_push PRIVATE nsr_bullet::sim)
# Where the package's data is: the program gives it to the library (sim/data_directory.h).
target_compile_definitions(step_fetch_push PRIVATE
  NSR_BULLET_INSTALLED_DATA_DIR="${nsr_bullet_DATA_DIR}")
