# tests/experiments/: the nsr command line, run in-process through nsr_cli.
nsr_add_test(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE nsr_cli)
nsr_add_test(action_file_test action_file_test.cpp)
target_link_libraries(action_file_test PRIVATE nsr_cli)
nsr_add_test(rollout_test rollout_test.cpp)
target_link_libraries(rollout_test PRIVATE nsr_cli)
