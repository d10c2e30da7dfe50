# tests/render/: the off-screen renderer (OSMesa) on scenes of the Fetch tasks, `nsr snapshot`,
# the video encoder, the bitmap font, captions, and OSMesa and FFmpeg loaded on first use only.
find_package(PNG REQUIRED)

nsr_add_test(scene_renderer_test scene_renderer_test.cpp)
# nsr_sim makes the envs whose snapshots are drawn; libpng reads written PNGs back.
target_link_libraries(scene_renderer_test PRIVATE nsr_render nsr_sim PNG::PNG)

nsr_add_test(snapshot_command_test snapshot_command_test.cpp)
target_link_libraries(snapshot_command_test PRIVATE nsr_cli nsr_render PNG::PNG)

nsr_add_test(video_encoder_test video_encoder_test.cpp)
target_link_libraries(video_encoder_test PRIVATE nsr_render GTest::gmock)

nsr_add_test(bitmap_font_test bitmap_font_test.cpp)
target_link_libraries(bitmap_font_test PRIVATE nsr_render)

nsr_add_test(caption_test caption_test.cpp)
target_link_libraries(caption_test PRIVATE nsr_render)

# The CPU post-process anti-aliasing of frames.
nsr_add_test(antialiasing_test antialiasing_test.cpp)
target_link_libraries(antialiasing_test PRIVATE nsr_render)

# OSMesa and FFmpeg loaded at run time: not at start-up, on first use; the loader's errors.
nsr_add_test(shared_library_test shared_library_test.cpp)
target_link_libraries(shared_library_test PRIVATE nsr_render GTest::gmock)

nsr_add_test(osmesa_library_test osmesa_library_test.cpp)
target_link_libraries(osmesa_library_test PRIVATE nsr_render)

nsr_add_test(ffmpeg_library_test ffmpeg_library_test.cpp)
target_link_libraries(ffmpeg_library_test PRIVATE nsr_render)
