# `cmake --install build --prefix P`: the nsr program, the libraries with their public headers,
# the data and a CMake package, laid out as
#   P/bin/nsr
#   P/lib/libnsr_{io,rl,sim,render,experiments}.a
#   P/include/nsr_bullet/{io,rl,sim,render,experiments}/*.h   (#include "sim/fetch_env.h")
#   P/share/nsr-bullet/{robots,meshes}/, experiments/{plot.py,quickstart.yaml,paper/}
#   P/lib/cmake/nsr_bullet/   find_package(nsr_bullet): nsr_bullet::io, ::goal_env, ::rl,
#                             ::sim, ::render, ::experiments
#   P/lib/python3/dist-packages/nsr_bullet/   the Python package (NSR_BUILD_PYTHON)
# Without rendering (NSR_WITH_RENDER=OFF) there is no libnsr_render.a and no ::render, and of
# render/'s headers only camera.h (the camera names and geometry that nsr_experiments has then,
# experiments/video_cameras.h includes it); experiments/episode_video.h is left out too.
# The installed programs find the data relative to themselves (sim/data_directory.h). Included
# by the top CMakeLists.txt after every library is defined; `cpack -G DEB` packages the same.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(NSR_INSTALL_INCLUDE_DIR "${CMAKE_INSTALL_INCLUDEDIR}/nsr_bullet")
set(NSR_INSTALL_DATA_DIR "${CMAKE_INSTALL_DATADIR}/nsr-bullet")
set(NSR_INSTALL_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/nsr_bullet")
set(NSR_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE PATH
    "Where `cmake --install` puts the nsr_bullet Python package (relative to the prefix)")

# ---------------------------------------------------------------------------------------------
# The libraries, as the package's namespaced targets
# ---------------------------------------------------------------------------------------------
set(NSR_INSTALLED_LIBRARIES nsr_io nsr_goal_env nsr_rl nsr_sim ${NSR_RENDER_LIBRARY} nsr_experiments)
foreach(target IN LISTS NSR_INSTALLED_LIBRARIES)
  string(REPLACE "nsr_" "" export_name "${target}")
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  target_include_directories(${target} INTERFACE "$<INSTALL_INTERFACE:${NSR_INSTALL_INCLUDE_DIR}>")
  # Static libraries built with sanitizers need their runtimes in whatever links them.
  if(NSR_SANITIZER_FLAGS)
    string(REPLACE "," "$<COMMA>" sanitizer_flags "${NSR_SANITIZER_FLAGS}")
    target_link_options(${target} INTERFACE "$<INSTALL_INTERFACE:${sanitizer_flags}>")
  endif()
endforeach()
# Code that includes the headers must see Eigen's objects as the libraries do (16-byte aligned,
# the top CMakeLists.txt says why), whatever its own -march.
target_compile_definitions(nsr_goal_env INTERFACE "$<INSTALL_INTERFACE:EIGEN_MAX_ALIGN_BYTES=16>")
install(TARGETS ${NSR_INSTALLED_LIBRARIES} EXPORT nsr_bullet_targets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
        LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(TARGETS nsr RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

# The public headers: every header of the libraries' folders (not the command line's, tests'
# or bindings').
if(NSR_WITH_RENDER)
  set(NSR_HEADER_FOLDERS io rl sim render experiments)
  set(NSR_HEADERS_LEFT_OUT "")
else()
  set(NSR_HEADER_FOLDERS io rl sim experiments)
  set(NSR_HEADERS_LEFT_OUT PATTERN "episode_video.h" EXCLUDE)
  install(FILES "${PROJECT_SOURCE_DIR}/render/camera.h" DESTINATION "${NSR_INSTALL_INCLUDE_DIR}/render")
endif()
foreach(folder IN LISTS NSR_HEADER_FOLDERS)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/${folder}/" DESTINATION "${NSR_INSTALL_INCLUDE_DIR}/${folder}"
          FILES_MATCHING PATTERN "*.h" PATTERN "cli" EXCLUDE PATTERN "paper" EXCLUDE
          ${NSR_HEADERS_LEFT_OUT})
endforeach()

# ---------------------------------------------------------------------------------------------
# The data
# ---------------------------------------------------------------------------------------------
install(DIRECTORY "${PROJECT_SOURCE_DIR}/robots" "${PROJECT_SOURCE_DIR}/meshes"
        DESTINATION "${NSR_INSTALL_DATA_DIR}")
install(FILES "${PROJECT_SOURCE_DIR}/experiments/plot.py" "${PROJECT_SOURCE_DIR}/experiments/quickstart.yaml"
        DESTINATION "${NSR_INSTALL_DATA_DIR}/experiments")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/experiments/paper" DESTINATION "${NSR_INSTALL_DATA_DIR}/experiments")

# ---------------------------------------------------------------------------------------------
# The CMake package
# ---------------------------------------------------------------------------------------------
# The MPI dependency only where nsr_rl was built with it.
get_target_property(NSR_RL_LINKS nsr_rl INTERFACE_LINK_LIBRARIES)
set(NSR_PACKAGE_NEEDS_MPI OFF)
if("MPI::MPI_CXX" IN_LIST NSR_RL_LINKS)
  set(NSR_PACKAGE_NEEDS_MPI ON)
endif()
install(EXPORT nsr_bullet_targets NAMESPACE nsr_bullet:: FILE nsr_bulletTargets.cmake
        DESTINATION "${NSR_INSTALL_CMAKE_DIR}")
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/nsr_bulletConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/nsr_bulletConfig.cmake"
                              INSTALL_DESTINATION "${NSR_INSTALL_CMAKE_DIR}"
                              PATH_VARS NSR_INSTALL_DATA_DIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/nsr_bulletConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/nsr_bulletConfig.cmake"
              "${PROJECT_BINARY_DIR}/nsr_bulletConfigVersion.cmake"
        DESTINATION "${NSR_INSTALL_CMAKE_DIR}")

# ---------------------------------------------------------------------------------------------
# The Python package
# ---------------------------------------------------------------------------------------------
if(TARGET nsr_python_core)
  install(TARGETS nsr_python_core LIBRARY DESTINATION "${NSR_PYTHON_INSTALL_DIR}/nsr_bullet")
  file(GLOB NSR_PYTHON_INSTALL_SOURCES "${PROJECT_SOURCE_DIR}/python/nsr_bullet/*.py")
  install(FILES ${NSR_PYTHON_INSTALL_SOURCES} DESTINATION "${NSR_PYTHON_INSTALL_DIR}/nsr_bullet")
endif()

# ---------------------------------------------------------------------------------------------
# A Debian package: `cd build && cpack -G DEB` (nsr-bullet_<version>_<arch>.deb, prefix /usr)
# ---------------------------------------------------------------------------------------------
set(CPACK_PACKAGE_NAME "nsr-bullet")
set(CPACK_PACKAGE_VENDOR "nsr-bullet")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "The Fetch manipulation benchmark in Bullet, with DDPG+HER and NSR")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "nsr-bullet developers")
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the runtime libraries' packages, from dpkg-shlibdeps
# Loaded at run time (dlopen) by the rendering, so invisible to dpkg-shlibdeps (Debian 12 names),
# and the Python package's numpy.
if(NSR_WITH_RENDER)
  set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
      "libosmesa6, libavcodec59, libavformat59, libswscale6, libavutil57, python3-numpy")
else()
  set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-numpy")
endif()
include(CPack)
