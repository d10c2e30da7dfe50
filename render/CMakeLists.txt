# render/: off-screen rendering of the scene (episode videos and plots of training runs). Later
# issues add the sources; until then nsr_render is an INTERFACE library so that other targets
# can already link it.
add_library(nsr_render INTERFACE)
target_include_directories(nsr_render INTERFACE "${PROJECT_SOURCE_DIR}")
target_compile_features(nsr_render INTERFACE cxx_std_20)
