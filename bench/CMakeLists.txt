# bench/: Google Benchmark programs. env_step_bench measures the cost of one env step (20
# physics substeps with the weld and finger servos).
add_executable(env_step_bench env_step_bench.cpp)
target_link_libraries(env_step_bench PRIVATE nsr_sim benchmark::benchmark)
# task_step_bench: env steps/s of the four tasks through FetchEnv and VectorEnv, against MuJoCo.
add_executable(task_step_bench task_step_bench.cpp)
target_link_libraries(task_step_bench PRIVATE nsr_sim benchmark::benchmark)
# learner_bench: updates/s of the learner and a whole training step, against PyTorch.
add_executable(learner_bench learner_bench.cpp)
target_link_libraries(learner_bench PRIVATE nsr_rl nsr_sim benchmark::benchmark)
# render_bench: frames per second of the off-screen renderer and MP4 encoding time per episode
# (only where render/ is built, NSR_WITH_RENDER).
if(NSR_WITH_RENDER)
  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE nsr_render nsr_sim benchmark::benchmark)
endif()
