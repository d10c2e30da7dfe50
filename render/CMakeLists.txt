# render/: off-screen rendering of the scene snapshots of sim/ (images for episode videos and
# `nsr snapshot`) with OSMesa, Mesa's OpenGL on the CPU (llvmpipe). No Bullet here: render/
# sees only sim/scene_snapshot.h (header only) and loads meshes itself with assimp.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# MP4 videos: H.264 through the FFmpeg libraries (render/video_encoder).
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)
find_package(PNG REQUIRED)

file(GLOB NSR_RENDER_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(nsr_render STATIC ${NSR_RENDER_SOURCES})
target_include_directories(nsr_render PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_features(nsr_render PUBLIC cxx_std_20)
target_link_libraries(nsr_render
  PUBLIC Eigen3::Eigen nsr_goal_env
  PRIVATE PkgConfig::OSMESA PkgConfig::FFMPEG PNG::PNG assimp::assimp)

