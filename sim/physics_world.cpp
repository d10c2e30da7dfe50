#include "sim/physics_world.h"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "sim/bullet_conversions.h"
#include "sim/collision_dispatcher.h"
#include "sim/collision_filter.h"
#include "sim/mujoco_contact_solver.h"
#include "sim/mujoco_joint_inertia.h"
#include "sim/multibody_world.h"
#include "sim/robot_row_constraint.h"

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// Bullet objects, destroyed in reverse order of construction
// ---------------------------------------------------------------------------------------------

struct BulletWorldParts {
  btDefaultCollisionConfiguration configuration;
  CollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  MujocoContactSolver solver;
  MultiBodyWorld world{&dispatcher, &broadphase, &solver, &configuration};
  CollisionFilter filter;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
};

namespace {

// MuJoCo combines the friction coefficients of two geoms with the maximum (Bullet: product).
btScalar max_friction(const btCollisionObject* a, const btCollisionObject* b) {
  return std::max(a->getFriction(), b->getFriction());
}
btScalar max_spinning_friction(const btCollisionObject* a, const btCollisionObject* b) {
  return std::max(a->getSpinningFriction(), b->getSpinningFriction());
}
btScalar max_rolling_friction(const btCollisionObject* a, const btCollisionObject* b) {
  return std::max(a->getRollingFriction(), b->getRollingFriction());
}

void apply_surface(btCollisionObject& object, const SurfaceProperties& surface) {
  object.setFriction(surface.sliding_friction);
  object.setSpinningFriction(surface.torsional_friction_m);
  object.setRollingFriction(surface.rolling_friction_m);
  object.setRestitution(surface.restitution);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

PhysicsWorld::PhysicsWorld(const WorldSettings& settings)
    : settings_(settings), parts_(std::make_unique<BulletWorldParts>()) {
  // Bullet keeps the combine rules in globals; every world of the project uses the max rule
  // (set once, so that worlds may be built on several threads).
  static std::once_flag combine_rules_installed;
  std::call_once(combine_rules_installed, [] {
    gCalculateCombinedFrictionCallback = &max_friction;
    gCalculateCombinedSpinningFrictionCallback = &max_spinning_friction;
    gCalculateCombinedRollingFrictionCallback = &max_rolling_friction;
  });

  btMultiBodyDynamicsWorld& world = parts_->world;
  parts_->dispatcher.set_contact_solver(&parts_->solver);
  parts_->dispatcher.set_skip_apart_pairs(settings_.skip_apart_pairs);
  parts_->solver.set_newton_solver(settings_.newton_solver);
  world.setGravity(to_bullet(settings_.gravity_W));
  world.getPairCache()->setOverlapFilterCallback(&parts_->filter);
  btContactSolverInfo& info = world.getSolverInfo();
  info.m_numIterations = settings_.solver_iterations;
  info.m_erp = settings_.contact_erp;
  info.m_erp2 = settings_.contact_erp;
  if (settings_.warm_start_robot_constraints) {
    info.m_solverMode |= SOLVER_USE_ARTICULATED_WARMSTARTING;
    info.m_articulatedWarmstartingFactor = 1.0;
  }
  info.m_splitImpulse = false;  // not implemented for multibodies: keep one rule for all
  info.m_linearSlop = settings_.linear_slop_m;
  info.m_globalCfm = 0.0;
  info.m_timeStep = settings_.timestep_s;
}

PhysicsWorld::~PhysicsWorld() {
  for (auto& body : parts_->bodies) parts_->world.removeRigidBody(body.get());
}

// ---------------------------------------------------------------------------------------------
// Stepping
// ---------------------------------------------------------------------------------------------

void PhysicsWorld::step(int substeps) {
  for (int i = 0; i < substeps; ++i) {
    for (SubstepListener* listener : listeners_) listener->before_substep(settings_.timestep_s);
    parts_->solver.remember_start_velocities(parts_->world);
    // maxSubSteps = 0: exactly one internal step of timestep_s, no interpolation.
    parts_->world.stepSimulation(settings_.timestep_s, 0, settings_.timestep_s);
    time_s_ += settings_.timestep_s;
    for (SubstepListener* listener : listeners_) listener->after_substep();
  }
}

// ---------------------------------------------------------------------------------------------
// Bodies
// ---------------------------------------------------------------------------------------------

BodyHandle PhysicsWorld::add_rigid_body(std::unique_ptr<btCollisionShape> shape,
                                        const Eigen::Isometry3d& X_WB, double mass_kg,
                                        const SurfaceProperties& surface, bool mujoco_box,
                                        bool mujoco_plane) {
  btCollisionShape* owned = own_shape(std::move(shape));
  // Bullet's solid-shape inertia (for boxes and cylinders MuJoCo's; the margin is not counted).
  btVector3 inertia(0, 0, 0);
  if (mass_kg > 0) owned->calculateLocalInertia(mass_kg, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(mass_kg, nullptr, owned, inertia);
  info.m_startWorldTransform = to_bullet(X_WB);
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  auto body = std::make_unique<btRigidBody>(info);
  apply_surface(*body, surface);
  if (surface.mujoco_contact)
    parts_->solver.set_contact_body(
        body.get(), ContactBody{{*surface.mujoco_contact, mass_kg > 0 ? 1.0 / mass_kg : 0.0,
                                 mujoco_box, mujoco_plane},
                                {}});
  if (mass_kg > 0) body->setActivationState(DISABLE_DEACTIVATION);
  parts_->world.addRigidBody(body.get());
  parts_->bodies.push_back(std::move(body));
  return BodyHandle{static_cast<int>(parts_->bodies.size()) - 1};
}

BodyHandle PhysicsWorld::add_ground_plane(double height_m, const SurfaceProperties& surface) {
  // A 100 m x 100 m slab rather than Bullet's infinite plane: the plane's infinite bounding box
  // overlaps every body in the broadphase, so each substep would test every link against it.
  const Eigen::Vector3d half_extents(50.0, 50.0, 0.5);
  return add_fixed_box(Eigen::Vector3d(0.0, 0.0, height_m - half_extents.z()), half_extents,
                       surface, /*mujoco_box=*/false);  // MuJoCo's floor is a plane
}

BodyHandle PhysicsWorld::add_static_box(const Eigen::Vector3d& p_WB,
                                        const Eigen::Vector3d& half_extents_m,
                                        const SurfaceProperties& surface) {
  return add_fixed_box(p_WB, half_extents_m, surface, /*mujoco_box=*/true);
}

BodyHandle PhysicsWorld::add_fixed_box(const Eigen::Vector3d& p_WB,
                                       const Eigen::Vector3d& half_extents_m,
                                       const SurfaceProperties& surface, bool mujoco_box) {
  auto box = std::make_unique<btBoxShape>(to_bullet(half_extents_m));
  box->setMargin(0.0);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = p_WB;
  return add_rigid_body(std::move(box), X_WB, 0.0, surface, mujoco_box, !mujoco_box);
}

BodyHandle PhysicsWorld::add_free_box(const Eigen::Isometry3d& X_WB,
                                      const Eigen::Vector3d& half_extents_m, double mass_kg,
                                      const SurfaceProperties& surface) {
  auto box = std::make_unique<btBoxShape>(to_bullet(half_extents_m));
  box->setMargin(0.001);
  return add_rigid_body(std::move(box), X_WB, mass_kg, surface, /*mujoco_box=*/true);
}

BodyHandle PhysicsWorld::add_free_cylinder(const Eigen::Isometry3d& X_WB, double radius_m,
                                           double half_height_m, double mass_kg,
                                           const SurfaceProperties& surface) {
  auto cylinder = std::make_unique<btCylinderShapeZ>(btVector3(radius_m, radius_m, half_height_m));
  cylinder->setMargin(0.001);
  return add_rigid_body(std::move(cylinder), X_WB, mass_kg, surface, /*mujoco_box=*/false);
}

Eigen::Isometry3d PhysicsWorld::body_pose(BodyHandle body) const {
  return to_eigen(parts_->bodies.at(body.index)->getWorldTransform());
}

Eigen::Vector3d PhysicsWorld::body_linear_velocity(BodyHandle body) const {
  return to_eigen(parts_->bodies.at(body.index)->getLinearVelocity());
}

Eigen::Vector3d PhysicsWorld::body_angular_velocity(BodyHandle body) const {
  return to_eigen(parts_->bodies.at(body.index)->getAngularVelocity());
}

void PhysicsWorld::set_body_velocity(BodyHandle body, const Eigen::Vector3d& v_W,
                                     const Eigen::Vector3d& w_W) {
  btRigidBody& rigid = *parts_->bodies.at(body.index);
  rigid.setLinearVelocity(to_bullet(v_W));
  rigid.setAngularVelocity(to_bullet(w_W));
  rigid.setInterpolationLinearVelocity(to_bullet(v_W));
  rigid.setInterpolationAngularVelocity(to_bullet(w_W));
}

void PhysicsWorld::set_body_pose(BodyHandle body, const Eigen::Isometry3d& X_WB) {
  btRigidBody& rigid = *parts_->bodies.at(body.index);
  // setCenterOfMassTransform also refreshes the world inverse inertia, which would otherwise
  // keep the previous orientation's until the next integration (a dependence on history).
  rigid.setCenterOfMassTransform(to_bullet(X_WB));
  rigid.setInterpolationWorldTransform(rigid.getWorldTransform());
  rigid.setLinearVelocity(btVector3(0, 0, 0));
  rigid.setAngularVelocity(btVector3(0, 0, 0));
  rigid.setInterpolationLinearVelocity(btVector3(0, 0, 0));
  rigid.setInterpolationAngularVelocity(btVector3(0, 0, 0));
  rigid.clearForces();
}

// ---------------------------------------------------------------------------------------------
// Collision filtering and statistics
// ---------------------------------------------------------------------------------------------

void PhysicsWorld::exclude_collision_pair(const btCollisionObject* a, const btCollisionObject* b) {
  parts_->filter.exclude(a, b);
  // Bullet applies the filter only when a pair first overlaps; drop one recorded before.
  btBroadphaseProxy* proxy_a = const_cast<btCollisionObject*>(a)->getBroadphaseHandle();
  btBroadphaseProxy* proxy_b = const_cast<btCollisionObject*>(b)->getBroadphaseHandle();
  if (proxy_a != nullptr && proxy_b != nullptr)
    parts_->world.getPairCache()->removeOverlappingPair(proxy_a, proxy_b, &parts_->dispatcher);
}

void PhysicsWorld::forget_collision_object(const btCollisionObject* object) {
  parts_->filter.forget(object);
  parts_->solver.forget_contact_body(object);
}

void PhysicsWorld::reset_collision_state() {
  btMultiBodyDynamicsWorld& world = parts_->world;
  // Every object with its filter, in the world's order.
  struct Entry {
    btCollisionObject* object;
    int group;
    int mask;
  };
  std::vector<Entry> entries;
  btCollisionObjectArray& objects = world.getCollisionObjectArray();
  for (int i = 0; i < objects.size(); ++i) {
    const btBroadphaseProxy* proxy = objects[i]->getBroadphaseHandle();
    entries.push_back({objects[i], proxy->m_collisionFilterGroup, proxy->m_collisionFilterMask});
  }
  for (auto it = entries.rbegin(); it != entries.rend(); ++it) {
    if (btRigidBody* body = btRigidBody::upcast(it->object))
      world.removeRigidBody(body);
    else
      world.removeCollisionObject(it->object);
  }
  parts_->broadphase.resetPool(&parts_->dispatcher);  // empty now: back to its initial state
  parts_->solver.clear_warm_start();
  for (const Entry& entry : entries) {
    if (btRigidBody* body = btRigidBody::upcast(entry.object))
      world.addRigidBody(body, entry.group, entry.mask);
    else
      world.addCollisionObject(entry.object, entry.group, entry.mask);
  }
}

int PhysicsWorld::contact_point_count() const {
  int count = 0;
  btCollisionDispatcher& dispatcher = parts_->dispatcher;
  for (int i = 0; i < dispatcher.getNumManifolds(); ++i)
    count += dispatcher.getManifoldByIndexInternal(i)->getNumContacts();
  return count;
}

void PhysicsWorld::set_mujoco_contact(const btCollisionObject* object, const ContactBody& body) {
  parts_->solver.set_contact_body(object, body);
}

const CollisionDispatcher& PhysicsWorld::collision_dispatcher() const { return parts_->dispatcher; }
const MujocoContactSolver& PhysicsWorld::contact_solver() const { return parts_->solver; }
MujocoContactSolver& PhysicsWorld::contact_solver() { return parts_->solver; }

// ---------------------------------------------------------------------------------------------
// Raw access
// ---------------------------------------------------------------------------------------------

btMultiBodyDynamicsWorld& PhysicsWorld::bullet_world() { return parts_->world; }

btCollisionShape* PhysicsWorld::own_shape(std::unique_ptr<btCollisionShape> shape) {
  parts_->shapes.push_back(std::move(shape));
  return parts_->shapes.back().get();
}

void PhysicsWorld::add_multibody_constraint(btMultiBodyConstraint* constraint) {
  parts_->world.addMultiBodyConstraint(constraint);
}

void PhysicsWorld::remove_multibody_constraint(btMultiBodyConstraint* constraint) {
  parts_->world.removeMultiBodyConstraint(constraint);
}

btRigidBody& PhysicsWorld::rigid_body(BodyHandle body) { return *parts_->bodies.at(body.index); }

bool PhysicsWorld::add_free_motion(MujocoJointInertia* inertia) {
  const btMultiBody& multibody = inertia->multibody();
  for (int link = 0; link < multibody.getNumLinks(); ++link) {
    const btCollisionObject* collider = multibody.getLink(link).m_collider;
    if (collider != nullptr && parts_->solver.contact_body(collider) == nullptr) return false;
  }
  btMultiBodyDynamicsWorld& world = parts_->world;
  for (int i = 0; i < world.getNumMultiBodyConstraints(); ++i) {
    btMultiBodyConstraint* constraint = world.getMultiBodyConstraint(i);
    const bool on_it =
        constraint->getMultiBodyA() == &multibody || constraint->getMultiBodyB() == &multibody;
    if (on_it && dynamic_cast<const RobotRowConstraint*>(constraint) == nullptr) return false;
  }
  parts_->world.add_free_motion(inertia);
  return true;
}

void PhysicsWorld::remove_free_motion(const MujocoJointInertia* inertia) {
  parts_->world.remove_free_motion(inertia);
}

void PhysicsWorld::add_substep_listener(SubstepListener* listener) {
  listeners_.push_back(listener);
}

void PhysicsWorld::remove_substep_listener(SubstepListener* listener) {
  listeners_.erase(std::remove(listeners_.begin(), listeners_.end(), listener), listeners_.end());
}

}  // namespace nsr::sim
