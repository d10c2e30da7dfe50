// MultiBodyWorld (sim/multibody_world): without the multibodies' predicted poses, a world steps
// exactly as Bullet's btMultiBodyDynamicsWorld does.

#include "sim/multibody_world.h"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <LinearMath/btDefaultMotionState.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

namespace nsr::sim {
namespace {

// A swinging two-link pendulum on a fixed base that strikes a free box resting on a static floor,
// in a world of type World.
template <typename World>
struct PendulumScene {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  World world{&dispatcher, &broadphase, &solver, &configuration};
  btBoxShape link_shape{btVector3(0.05, 0.05, 0.25)};
  btBoxShape box_shape{btVector3(0.1, 0.1, 0.1)};
  btBoxShape floor_shape{btVector3(5, 5, 0.5)};
  std::unique_ptr<btMultiBody> pendulum;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::unique_ptr<btDefaultMotionState> box_motion, floor_motion;
  std::unique_ptr<btRigidBody> box, floor;

  PendulumScene() {
    world.setGravity(btVector3(0, 0, -9.81));
    // The floor's top at z = 0, the box on it below the pendulum's swing.
    floor_motion = std::make_unique<btDefaultMotionState>(
        btTransform(btQuaternion::getIdentity(), btVector3(0, 0, -0.5)));
    floor = std::make_unique<btRigidBody>(0.0, floor_motion.get(), &floor_shape);
    world.addRigidBody(floor.get());
    btVector3 box_inertia;
    box_shape.calculateLocalInertia(2.0, box_inertia);
    box_motion = std::make_unique<btDefaultMotionState>(
        btTransform(btQuaternion::getIdentity(), btVector3(0.3, 0, 0.1)));
    box = std::make_unique<btRigidBody>(2.0, box_motion.get(), &box_shape, box_inertia);
    box->setActivationState(DISABLE_DEACTIVATION);
    world.addRigidBody(box.get());
    // The pendulum: hinges about y at z = 1.1, links 0.5 m long, swung out horizontally.
    pendulum = std::make_unique<btMultiBody>(2, 0.0, btVector3(0, 0, 0), true, false);
    pendulum->setBasePos(btVector3(0, 0, 1.1));
    btVector3 link_inertia;
    link_shape.calculateLocalInertia(1.0, link_inertia);
    for (int i = 0; i < 2; ++i)
      pendulum->setupRevolute(i, 1.0, link_inertia, i - 1, btQuaternion::getIdentity(),
                              btVector3(0, 1, 0), btVector3(0, 0, i == 0 ? 0.0 : -0.25),
                              btVector3(0, 0, -0.25), false);
    pendulum->setJointPos(0, -1.5);
    pendulum->setJointPos(1, 0.3);
    pendulum->finalizeMultiDof();
    pendulum->setLinearDamping(0);
    pendulum->setAngularDamping(0);
    world.addMultiBody(pendulum.get());
    btAlignedObjectArray<btQuaternion> scratch_q;
    btAlignedObjectArray<btVector3> scratch_m;
    pendulum->forwardKinematics(scratch_q, scratch_m);
    for (int i = 0; i < 2; ++i) {
      auto collider = std::make_unique<btMultiBodyLinkCollider>(pendulum.get(), i);
      collider->setCollisionShape(&link_shape);
      world.addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter,
                               btBroadphaseProxy::AllFilter);
      pendulum->getLink(i).m_collider = collider.get();
      colliders.push_back(std::move(collider));
    }
    pendulum->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
    for (auto& collider : colliders)
      collider->setInterpolationWorldTransform(collider->getWorldTransform());
  }
  ~PendulumScene() {
    for (auto& collider : colliders) world.removeCollisionObject(collider.get());
    world.removeMultiBody(pendulum.get());
    world.removeRigidBody(box.get());
    world.removeRigidBody(floor.get());
  }
};

TEST(MultiBodyWorld, StepsAsBulletsWorldBitForBit) {
  PendulumScene<btMultiBodyDynamicsWorld> bullet;
  PendulumScene<MultiBodyWorld> ours;
  int manifolds_with_points = 0;
  for (int step = 0; step < 400; ++step) {
    bullet.world.stepSimulation(0.002, 0);
    ours.world.stepSimulation(0.002, 0);
    for (int i = 0; i < 2; ++i) {
      ASSERT_EQ(bullet.pendulum->getJointPos(i), ours.pendulum->getJointPos(i)) << "step " << step;
      ASSERT_EQ(bullet.pendulum->getJointVel(i), ours.pendulum->getJointVel(i)) << "step " << step;
    }
    const btTransform& X_bullet = bullet.box->getWorldTransform();
    const btTransform& X_ours = ours.box->getWorldTransform();
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(X_bullet.getOrigin()[k], X_ours.getOrigin()[k]) << "step " << step;
      ASSERT_EQ(X_bullet.getBasis()[k], X_ours.getBasis()[k]) << "step " << step;
    }
    for (int m = 0; m < ours.dispatcher.getNumManifolds(); ++m)
      if (ours.dispatcher.getManifoldByIndexInternal(m)->getNumContacts() > 0 &&
          (ours.dispatcher.getManifoldByIndexInternal(m)->getBody0() == ours.colliders[1].get() ||
           ours.dispatcher.getManifoldByIndexInternal(m)->getBody1() == ours.colliders[1].get()))
        ++manifolds_with_points;
  }
  // The pendulum did strike the box (the comparison covers contacts), and the box moved.
  EXPECT_GT(manifolds_with_points, 0);
  EXPECT_GT(std::abs(ours.box->getWorldTransform().getOrigin().x() - 0.3), 0.05);
}

}  // namespace
}  // namespace nsr::sim
