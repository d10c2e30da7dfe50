# render/: off-screen rendering of the scene snapshots of sim/ (images for episode videos and
# `nsr snapshot`) with OSMesa, Mesa's OpenGL on the CPU (llvmpipe). No Bullet here: render/
# sees only sim/scene_snapshot.h (header only) and loads meshes itself with assimp.
#
# OSMesa and FFmpeg are not linked: render/osmesa_library and render/ffmpeg_library open them
# with dlopen on first use, so that a program that never renders or writes a video does not
# load them (and the LLVM, codec and other libraries they bring) at start-up. Only their headers
# (include directories and flags from pkg-config) are used here.
pkg_check_modules(OSMESA REQUIRED osmesa)
# MP4 videos: H.264 through the FFmpeg libraries (render/video_encoder).
pkg_check_modules(FFMPEG REQUIRED libavcodec libavformat libswscale libavutil)
find_package(PNG REQUIRED)

# The soname of the libOSMesa built against (its SONAME entry, e.g. libOSMesa.so.8), which
# render/osmesa_library dlopens. FFmpeg's sonames come from the version macros of its headers.
find_library(NSR_OSMESA_LIBRARY NAMES OSMesa HINTS ${OSMESA_LIBRARY_DIRS})
set(NSR_OSMESA_SONAME "")
if(NSR_OSMESA_LIBRARY AND CMAKE_OBJDUMP)
  execute_process(COMMAND "${CMAKE_OBJDUMP}" -p "${NSR_OSMESA_LIBRARY}"
    OUTPUT_VARIABLE NSR_OSMESA_DYNAMIC_SECTION ERROR_QUIET RESULT_VARIABLE NSR_OBJDUMP_RESULT)
  if(NSR_OBJDUMP_RESULT EQUAL 0 AND NSR_OSMESA_DYNAMIC_SECTION MATCHES "SONAME +([^ \n]+)")
    set(NSR_OSMESA_SONAME "${CMAKE_MATCH_1}")
  endif()
endif()
if(NSR_OSMESA_SONAME STREQUAL "")
  message(STATUS "render/: no SONAME read from libOSMesa; dlopen will use libOSMesa.so.8")
else()
  message(STATUS "render/: OSMesa is loaded at run time as ${NSR_OSMESA_SONAME}")
endif()

file(GLOB NSR_RENDER_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(nsr_render STATIC ${NSR_RENDER_SOURCES})
target_include_directories(nsr_render PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
# OSMesa's and FFmpeg's headers; public because render/osmesa_library.h and
# render/ffmpeg_library.h include them (the tests of those tables do too).
target_include_directories(nsr_render SYSTEM PUBLIC ${OSMESA_INCLUDE_DIRS} ${FFMPEG_INCLUDE_DIRS})
target_compile_options(nsr_render PUBLIC ${OSMESA_CFLAGS_OTHER} ${FFMPEG_CFLAGS_OTHER})
if(NOT NSR_OSMESA_SONAME STREQUAL "")
  target_compile_definitions(nsr_render PRIVATE "NSR_OSMESA_SONAME=\"${NSR_OSMESA_SONAME}\"")
endif()
target_compile_features(nsr_render PUBLIC cxx_std_20)
# nsr_io: PNGs and MP4s are written through its AtomicFileWriter (render/video_encoder.h takes one).
target_link_libraries(nsr_render
  PUBLIC Eigen3::Eigen nsr_goal_env nsr_io
  PRIVATE PNG::PNG assimp::assimp ${CMAKE_DL_LIBS})
