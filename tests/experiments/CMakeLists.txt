# tests/experiments/: the nsr command line, run in-process through nsr_cli.
nsr_add_test(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE nsr_cli)
nsr_add_test(action_file_test action_file_test.cpp)
target_link_libraries(action_file_test PRIVATE nsr_cli)
nsr_add_test(rollout_test rollout_test.cpp)
target_link_libraries(rollout_test PRIVATE nsr_cli)
# The learner of rl/ on the Bullet FetchReach of sim/.
nsr_add_test(fetch_reach_learning_test fetch_reach_learning_test.cpp)
target_link_libraries(fetch_reach_learning_test PRIVATE nsr_rl nsr_sim)
