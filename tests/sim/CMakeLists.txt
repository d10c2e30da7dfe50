# tests/sim/: the suites of the sim library (URDF loader, mesh library, Fetch robot).
# Fixtures live in tests/data/; the tests find them through NSR_TEST_DATA_DIR (and the project's
# own meshes through NSR_PROJECT_DIR), so they pass from any working directory.

# nsr_add_sim_test(name source): a suite linked to nsr_sim and GoogleMock, with the data paths.
function(nsr_add_sim_test name source)
  nsr_add_test(${name} ${source})
  target_link_libraries(${name} PRIVATE nsr_sim GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    NSR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    NSR_PROJECT_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

nsr_add_sim_test(urdf_loader_test urdf_loader_test.cpp)
nsr_add_sim_test(mesh_library_test mesh_library_test.cpp)
nsr_add_sim_test(collision_dispatcher_test collision_dispatcher_test.cpp)
nsr_add_sim_test(primal_newton_solver_test primal_newton_solver_test.cpp)
nsr_add_sim_test(multibody_world_test multibody_world_test.cpp)

# The Fetch robot (sim/fetch_robot*).
nsr_add_sim_test(fetch_robot_test fetch_robot_test.cpp)
nsr_add_sim_test(scripted_policies_test scripted_policies_test.cpp)
nsr_add_sim_test(vector_env_test vector_env_test.cpp)
# The Fetch tasks as goal environments, and replays of MuJoCo's reference traces.
nsr_add_sim_test(fetch_env_test fetch_env_test.cpp)
nsr_add_sim_test(mujoco_trace_test mujoco_trace_test.cpp)
# MuJoCo's single-point puck-table contact and the objects' free-joint damping.
nsr_add_sim_test(mujoco_convex_collision_test mujoco_convex_collision_test.cpp)
nsr_add_sim_test(free_body_damping_test free_body_damping_test.cpp)
# MuJoCo's contact parameters and soft pyramidal contacts.
nsr_add_sim_test(contact_material_test contact_material_test.cpp)
nsr_add_sim_test(mujoco_contact_solver_test mujoco_contact_solver_test.cpp)
nsr_add_sim_test(soft_joint_limit_constraint_test soft_joint_limit_constraint_test.cpp)
nsr_add_sim_test(mujoco_joint_inertia_test mujoco_joint_inertia_test.cpp)
nsr_add_sim_test(robot_row_constraint_test robot_row_constraint_test.cpp)
nsr_add_sim_test(joint_limit_constraint_test joint_limit_constraint_test.cpp)
nsr_add_sim_test(simulator_fingerprint_test simulator_fingerprint_test.cpp)
