# tests/render/: the off-screen renderer (OSMesa) on scenes of the Fetch tasks, and
# `nsr snapshot`.
find_package(PNG REQUIRED)

nsr_add_test(scene_renderer_test scene_renderer_test.cpp)
# nsr_sim makes the envs whose snapshots are drawn; libpng reads written PNGs back.
target_link_libraries(scene_renderer_test PRIVATE nsr_render nsr_sim PNG::PNG)

nsr_add_test(snapshot_command_test snapshot_command_test.cpp)
target_link_libraries(snapshot_command_test PRIVATE nsr_cli nsr_render PNG::PNG)

nsr_add_test(video_encoder_test video_encoder_test.cpp)
target_link_libraries(video_encoder_test PRIVATE nsr_render GTest::gmock)
