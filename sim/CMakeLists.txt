# nsr_sim: URDF -> Bullet multibody, the world, end-effector control and the Fetch tasks.
add_library(nsr_sim
  collision_dispatcher.cpp
  collision_filter.cpp
  contact_material.cpp
  data_directory.cpp
  fetch_env.cpp
  fetch_robot.cpp
  fetch_task.cpp
  free_body_damping.cpp
  joint_damping_forces.cpp
  joint_limit_constraint.cpp
  joint_spring_damper_constraint.cpp
  mesh_library.cpp
  mujoco_contact_solver.cpp
  mujoco_contact_solver_iteration.cpp
  mujoco_contact_solver_newton.cpp
  mujoco_convex_collision.cpp
  mujoco_joint_inertia.cpp
  multibody_world.cpp
  physics_world.cpp
  primal_newton_solver.cpp
  pick_and_place_policy.cpp
  push_policy.cpp
  robot_row_constraint.cpp
  reach_policy.cpp
  robot_model.cpp
  scripted_policy.cpp
  simulator_fingerprint.cpp
  soft_constraint.cpp
  soft_joint_limit_constraint.cpp
  soft_weld_constraint.cpp
  urdf_loader.cpp
  vector_env.cpp
)
target_include_directories(nsr_sim PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
target_compile_definitions(nsr_sim PRIVATE NSR_DATA_DIR="${NSR_DATA_DIR}")
# TinyXML (libtinyxml-dev, urdfdom's own XML parser) reports where malformed XML breaks.
find_library(TINYXML_LIBRARY tinyxml REQUIRED)
target_link_libraries(nsr_sim
  PUBLIC PkgConfig::BULLET Eigen3::Eigen nsr_goal_env
  PRIVATE ${urdfdom_LIBRARIES} assimp::assimp ${TINYXML_LIBRARY} PkgConfig::CCD)
target_include_directories(nsr_sim PRIVATE ${urdfdom_INCLUDE_DIRS})
# VectorEnv's worker threads.
target_link_libraries(nsr_sim PUBLIC Threads::Threads)
# RobotRowConstraint::fill_robot_row sums as Bullet's fillMultiBodyConstraint (built without FMA)
# does, JointLimitConstraint's right-hand side as btMultiBodyJointLimitConstraint's, and
# MujocoContactSolver's sweep as its resolveSingleConstraintRowGeneric, so that they stay
# bit-identical to Bullet's own.
set_source_files_properties(robot_row_constraint.cpp joint_limit_constraint.cpp
                            mujoco_contact_solver_iteration.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
