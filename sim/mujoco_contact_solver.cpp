#include "sim/mujoco_contact_solver.h"

#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <array>
#include <limits>

#include "sim/bullet_conversions.h"
#include "sim/mujoco_convex_collision.h"
#include "sim/mujoco_joint_inertia.h"
#include "sim/robot_row_constraint.h"

namespace nsr::sim {
namespace {

// A point of a contact seen again in the next substep lies within this of where it was on A
// (the corners of a box sliding at 0.1 m/s move 0.2 mm per substep).
constexpr double kWarmStartMatchDistance_m = 0.002;

// A manifold's place in the solver's order: its two objects (their indices in the world) and,
// for a compound's manifold, the parts its points are on.
std::array<int, 4> manifold_order_key(const btPersistentManifold& manifold) {
  const bool points = manifold.getNumContacts() > 0;
  return {manifold.getBody0()->getWorldArrayIndex(), manifold.getBody1()->getWorldArrayIndex(),
          points ? manifold.getContactPoint(0).m_index0 : -1,
          points ? manifold.getContactPoint(0).m_index1 : -1};
}

// One part of a collider's shape: a compound's child, or the lone shape itself (index -1, as
// Bullet's contact points number the parts), with its pose in world.
struct ShapePart {
  const btCollisionShape* shape;
  Eigen::Isometry3d X_WP;
  int index;
};
int part_count(const btCollisionShape& shape) {
  return shape.isCompound() ? static_cast<const btCompoundShape&>(shape).getNumChildShapes() : 1;
}
ShapePart shape_part(const btCollisionShape& shape, const Eigen::Isometry3d& X_WO, int part) {
  if (!shape.isCompound()) return {&shape, X_WO, -1};
  const auto& compound = static_cast<const btCompoundShape&>(shape);
  return {compound.getChildShape(part), X_WO * to_eigen(compound.getChildTransform(part)), part};
}

// A cylinder along its local z (MuJoCo's cylinder geom).
bool is_z_cylinder(const btCollisionShape& shape) {
  return shape.getShapeType() == CYLINDER_SHAPE_PROXYTYPE &&
         static_cast<const btCylinderShape&>(shape).getUpAxis() == 2;
}

// A box, or a compound of boxes only.
bool is_boxes(const btCollisionShape& shape) {
  if (shape.getShapeType() == BOX_SHAPE_PROXYTYPE) return true;
  if (!shape.isCompound()) return false;
  const auto& compound = static_cast<const btCompoundShape&>(shape);
  for (int i = 0; i < compound.getNumChildShapes(); ++i)
    if (compound.getChildShape(i)->getShapeType() != BOX_SHAPE_PROXYTYPE) return false;
  return compound.getNumChildShapes() > 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// MuJoCo's contact distance
// ---------------------------------------------------------------------------------------------

MujocoContactDistance mujoco_contact_distance(double bullet_distance, const ContactGeom& a,
                                              const ContactGeom& b) {
  // Bullet measured between shapes grown by their margins; MuJoCo's geometric distance is
  // that plus both growths, and MuJoCo has a contact below the larger margin.
  const double geometric = bullet_distance + a.material.margin_m + b.material.margin_m;
  const double margin = std::max(a.material.margin_m, b.material.margin_m);
  MujocoContactDistance result;
  result.active = geometric < margin;
  const double reported = a.box && b.box ? 0.5 * geometric : geometric;  // mjc_BoxBox's half depth
  result.r = reported - margin;
  return result;
}

void plane_mesh_points(const std::vector<Eigen::Vector3d>& p_HV, const Eigen::Isometry3d& X_WH,
                       const Eigen::Vector3d& p_WP, const Eigen::Vector3d& n_W, double margin_m,
                       std::vector<PlaneMeshPoint>& points) {
  constexpr std::size_t kMaxPlaneMesh = 3;     // MuJoCo 2.2.2's maxplanemesh
  constexpr double kTolerancePlaneMesh = 0.3;  // and tolplanemesh (x the bounding radius)
  points.clear();
  if (p_HV.empty()) return;
  // The support point along -n, and the mesh's bounding radius about its frame's origin.
  int deepest = 0;
  double deepest_distance = std::numeric_limits<double>::infinity();
  double radius = 0.0;
  for (std::size_t i = 0; i < p_HV.size(); ++i) {
    const double distance = n_W.dot(X_WH * p_HV[i] - p_WP);
    if (distance < deepest_distance) {
      deepest_distance = distance;
      deepest = static_cast<int>(i);
    }
    radius = std::max(radius, p_HV[i].norm());
  }
  if (deepest_distance > margin_m) return;
  points.push_back({X_WH * p_HV[deepest], p_HV[deepest], deepest_distance});
  for (std::size_t i = 0; i < p_HV.size() && points.size() < kMaxPlaneMesh; ++i) {
    if (static_cast<int>(i) == deepest) continue;
    const Eigen::Vector3d p_WV = X_WH * p_HV[i];
    const double distance = n_W.dot(p_WV - p_WP);
    if (!(distance < margin_m)) continue;
    if ((p_WV - points.front().p_WV).norm() < kTolerancePlaneMesh * radius) continue;
    points.push_back({p_WV, p_HV[i], distance});
  }
}

// ---------------------------------------------------------------------------------------------
// Colliders and per-substep state
// ---------------------------------------------------------------------------------------------

void MujocoContactSolver::set_contact_body(const btCollisionObject* object,
                                           const ContactBody& body) {
  contact_bodies_[object] = body;
}

void MujocoContactSolver::forget_contact_body(const btCollisionObject* object) {
  contact_bodies_.erase(object);
  clear_warm_start();
}

const ContactBody* MujocoContactSolver::contact_body(const btCollisionObject* object) const {
  auto it = contact_bodies_.find(object);
  return it == contact_bodies_.end() ? nullptr : &it->second;
}

void MujocoContactSolver::remember_start_velocities(btMultiBodyDynamicsWorld& world) {
  for (int i = 0; i < world.getNumMultibodies(); ++i) {
    const btMultiBody* multibody = world.getMultiBody(i);
    const int size = 6 + multibody->getNumDofs();
    std::vector<double>& velocities = start_velocities_[multibody];
    velocities.resize(size);
    const btScalar* qdot = multibody->getVelocityVector();
    for (int k = 0; k < size; ++k) velocities[k] = qdot[k];
  }
}

void MujocoContactSolver::add_joint_inertia(MujocoJointInertia* inertia) {
  joint_inertias_.push_back(inertia);
}

void MujocoContactSolver::remove_joint_inertia(const MujocoJointInertia* inertia) {
  std::erase(joint_inertias_, inertia);
}

MujocoJointInertia* MujocoContactSolver::joint_inertia(const btMultiBody* multibody) const {
  for (MujocoJointInertia* inertia : joint_inertias_)
    if (&inertia->multibody() == multibody) return inertia;
  return nullptr;
}

const MujocoJointInertia* MujocoContactSolver::active_joint_inertia(
    const btMultiBody* multibody) const {
  for (const MujocoJointInertia* inertia : joint_inertias_)
    if (&inertia->multibody() == multibody && inertia->active()) return inertia;
  return nullptr;
}

void MujocoContactSolver::clear_warm_start() {
  previous_contacts_.clear();
  previous_impulses_.clear();
}

void MujocoContactSolver::set_free_body_damping(const btRigidBody* body, double damping) {
  forget_free_body_damping(body);
  damped_bodies_.emplace_back(body, damping);
}

void MujocoContactSolver::forget_free_body_damping(const btRigidBody* body) {
  std::erase_if(damped_bodies_, [body](const auto& entry) { return entry.first == body; });
}

bool MujocoContactSolver::is_plane_mesh_pair(const btCollisionObject* a,
                                             const btCollisionObject* b) const {
  const ContactBody* body_a = contact_body(a);
  const ContactBody* body_b = contact_body(b);
  if (body_a == nullptr || body_b == nullptr) return false;
  const btCollisionObject* hull = body_a->geom.plane ? b : body_b->geom.plane ? a : nullptr;
  return hull != nullptr &&
         (hull->getCollisionShape()->getShapeType() == CONVEX_HULL_SHAPE_PROXYTYPE ||
          hull->getCollisionShape()->isCompound());
}

bool MujocoContactSolver::is_convex_pair(const btCollisionObject* a,
                                         const btCollisionObject* b) const {
  const ContactBody* body_a = contact_body(a);
  const ContactBody* body_b = contact_body(b);
  if (body_a == nullptr || body_b == nullptr || body_a->geom.plane || body_b->geom.plane)
    return false;
  const btCollisionShape& shape_a = *a->getCollisionShape();
  const btCollisionShape& shape_b = *b->getCollisionShape();
  return (is_z_cylinder(shape_a) && is_boxes(shape_b)) ||
         (is_z_cylinder(shape_b) && is_boxes(shape_a));
}

MujocoContactSolver::ContactReport MujocoContactSolver::contact_report(int contact) const {
  const ContactRecord& record = previous_contacts_.at(contact);
  return {record.object_a, record.object_b, record.r,
          record.p_WC,     record.normal_W, record.normal_force_N};
}

// ---------------------------------------------------------------------------------------------
// Setup: Bullet's rows, then ours
// ---------------------------------------------------------------------------------------------

btScalar MujocoContactSolver::solveGroupCacheFriendlySetup(
    btCollisionObject** bodies, int numBodies, btPersistentManifold** manifoldPtr, int numManifolds,
    btTypedConstraint** constraints, int numConstraints, const btContactSolverInfo& infoGlobal,
    btIDebugDraw* debugDrawer) {
  // MuJoCo's armature: the free velocities through (M + A)^-1 before any row reads them.
  for (MujocoJointInertia* inertia : joint_inertias_) {
    const auto start = start_velocities_.find(&inertia->multibody());
    if (start != start_velocities_.end() &&
        static_cast<int>(start->second.size()) == 6 + inertia->multibody().getNumDofs())
      inertia->begin_solve(start->second);
  }
  bullet_manifolds_.clear();
  mujoco_manifolds_.clear();
  for (int i = 0; i < numManifolds; ++i) {
    btPersistentManifold* manifold = manifoldPtr[i];
    const bool ours = contact_body(manifold->getBody0()) != nullptr &&
                      contact_body(manifold->getBody1()) != nullptr;
    (ours ? mujoco_manifolds_ : bullet_manifolds_).push_back(manifold);
  }
  // Our manifolds in an order of their own (the pair's objects, then its parts), not the
  // dispatcher's, which depends on when each manifold was made: the rows, and so the rounding of
  // the solve, then depend on the contacts alone (sim/collision_dispatcher skips the narrowphase
  // of apart pairs, which makes and drops their empty manifolds at other times than Bullet's).
  std::stable_sort(mujoco_manifolds_.begin(), mujoco_manifolds_.end(),
                   [](const btPersistentManifold* x, const btPersistentManifold* y) {
                     return manifold_order_key(*x) < manifold_order_key(*y);
                   });
  const btScalar result = btMultiBodyConstraintSolver::solveGroupCacheFriendlySetup(
      bodies, numBodies, bullet_manifolds_.data(), static_cast<int>(bullet_manifolds_.size()),
      constraints, numConstraints, infoGlobal, debugDrawer);

  bullet_normal_row_count_ = m_multiBodyNormalContactConstraints.size();
  correct_rows(m_multiBodyNonContactConstraints, 0);
  correct_rows(m_multiBodyNormalContactConstraints, 0);
  correct_rows(m_multiBodyFrictionContactConstraints, 0);
  contacts_.clear();
  for (btPersistentManifold* manifold : mujoco_manifolds_) {
    auto* object_a = const_cast<btCollisionObject*>(manifold->getBody0());
    auto* object_b = const_cast<btCollisionObject*>(manifold->getBody1());
    const ContactBody& body_a = *contact_body(object_a);
    const ContactBody& body_b = *contact_body(object_b);
    const RowSide a = row_side(*object_a, infoGlobal);
    const RowSide b = row_side(*object_b, infoGlobal);
    if (a.multibody == nullptr && b.multibody == nullptr && a.solver_body == m_fixedBodyId &&
        b.solver_body == m_fixedBodyId)
      continue;  // two fixed things
    // A convex mesh on a MuJoCo plane: MuJoCo's plane-mesh points instead of Bullet's.
    if (is_plane_mesh_pair(object_a, object_b)) {
      add_plane_mesh_contacts(object_a, object_b, body_a, body_b, a, b, infoGlobal);
      continue;
    }
    // A cylinder against boxes: MuJoCo's convex collision instead of Bullet's points.
    if (is_convex_pair(object_a, object_b)) {
      add_convex_contacts(object_a, object_b, body_a, body_b, a, b, infoGlobal);
      continue;
    }
    for (int j = 0; j < manifold->getNumContacts(); ++j) {
      const btManifoldPoint& point = manifold->getContactPoint(j);
      const ContactGeom& geom_a = body_a.geom_of_part(point.m_index0);
      const ContactGeom& geom_b = body_b.geom_of_part(point.m_index1);
      const MujocoContactDistance distance =
          mujoco_contact_distance(point.getDistance(), geom_a, geom_b);
      if (!distance.active) continue;
      add_contact(object_a, object_b, a, b, mix_contact_materials(geom_a.material, geom_b.material),
                  geom_a.inverse_weight + geom_b.inverse_weight, distance.r, point, infoGlobal);
    }
  }
  return result;
}

btScalar MujocoContactSolver::solveGroupCacheFriendlyFinish(btCollisionObject** bodies,
                                                            int numBodies,
                                                            const btContactSolverInfo& infoGlobal) {
  // Our rows' impulses, for the next substep's warm start and the contact reports.
  const int first = bullet_normal_row_count_;
  previous_impulses_.resize(m_multiBodyNormalContactConstraints.size() - first);
  for (int i = first; i < m_multiBodyNormalContactConstraints.size(); ++i) {
    const btMultiBodySolverConstraint& row = m_multiBodyNormalContactConstraints[i];
    previous_impulses_[i - first] = row.m_appliedImpulse;
    if (row.m_multiBodyA) row.m_multiBodyA->setCompanionId(-1);
    if (row.m_multiBodyB) row.m_multiBodyB->setCompanionId(-1);
  }
  for (ContactRecord& contact : contacts_) {
    double sum = 0.0;
    for (int k = 0; k < contact.row_count; ++k) sum += previous_impulses_[contact.first_row + k];
    contact.normal_force_N = sum / infoGlobal.m_timeStep;
  }
  previous_contacts_.swap(contacts_);
  m_multiBodyNormalContactConstraints.resize(first);
  // MuJoCo's implicit joint damping on the substep's velocity change.
  for (MujocoJointInertia* inertia : joint_inertias_)
    if (inertia->active()) inertia->end_solve(start_velocities_.at(&inertia->multibody()));
  // And the free bodies': their velocity change (the impulses' and gravity's) through M + dt D,
  // per dof (linear in world, angular about the body's principal axes).
  const double dt = infoGlobal.m_timeStep;
  for (const auto& [body, damping] : damped_bodies_) {
    const int id = body->getCompanionId();
    if (id < 0 || id >= m_tmpSolverBodyPool.size() ||
        m_tmpSolverBodyPool[id].m_originalBody != body || body->getInvMass() <= 0)
      continue;
    btSolverBody& solver_body = m_tmpSolverBodyPool[id];
    const btScalar mass = 1.0 / body->getInvMass();
    const btScalar linear_scale = mass / (mass + dt * damping);
    solver_body.internalGetDeltaLinearVelocity() *= linear_scale;
    solver_body.m_externalForceImpulse *= linear_scale;
    const btMatrix3x3& R_WB = body->getWorldTransform().getBasis();
    btVector3 delta_B = R_WB.transpose() * solver_body.internalGetDeltaAngularVelocity();
    btVector3 external_B = R_WB.transpose() * solver_body.m_externalTorqueImpulse;
    const btVector3& inverse_inertia = body->getInvInertiaDiagLocal();
    for (int i = 0; i < 3; ++i) {
      if (inverse_inertia[i] <= 0) continue;
      const btScalar inertia = 1.0 / inverse_inertia[i];
      const btScalar scale = inertia / (inertia + dt * damping);
      delta_B[i] *= scale;
      external_B[i] *= scale;
    }
    solver_body.internalGetDeltaAngularVelocity() = R_WB * delta_B;
    solver_body.m_externalTorqueImpulse = R_WB * external_B;
  }
  return btMultiBodyConstraintSolver::solveGroupCacheFriendlyFinish(bodies, numBodies, infoGlobal);
}

MujocoContactSolver::RowSide MujocoContactSolver::row_side(btCollisionObject& object,
                                                           const btContactSolverInfo& info) {
  RowSide side;
  if (const btMultiBodyLinkCollider* collider = btMultiBodyLinkCollider::upcast(&object)) {
    if (!(collider->m_link < 0 && collider->m_multiBody->hasFixedBase())) {
      side.multibody = collider->m_multiBody;
      side.link = collider->m_link;
      return side;
    }
    // A fixed base moves with nothing: it is the fixed body.
    if (m_fixedBodyId < 0) {
      m_fixedBodyId = m_tmpSolverBodyPool.size();
      initSolverBody(&m_tmpSolverBodyPool.expand(), nullptr, info.m_timeStep);
    }
    side.solver_body = m_fixedBodyId;
    return side;
  }
  side.solver_body = getOrInitSolverBody(object, info.m_timeStep);
  return side;
}

// ---------------------------------------------------------------------------------------------
// One contact: its pyramid edges
// ---------------------------------------------------------------------------------------------

void MujocoContactSolver::add_plane_mesh_contacts(btCollisionObject* object_a,
                                                  btCollisionObject* object_b,
                                                  const ContactBody& body_a,
                                                  const ContactBody& body_b, const RowSide& a,
                                                  const RowSide& b,
                                                  const btContactSolverInfo& info) {
  const bool plane_is_a = body_a.geom.plane;
  const btCollisionObject& plane = plane_is_a ? *object_a : *object_b;
  const btCollisionObject& hull = plane_is_a ? *object_b : *object_a;
  const ContactGeom& plane_geom = plane_is_a ? body_a.geom : body_b.geom;
  // The plane: the top face of the box.
  const auto& box = static_cast<const btBoxShape&>(*plane.getCollisionShape());
  const Eigen::Isometry3d X_WB = to_eigen(plane.getWorldTransform());
  const Eigen::Vector3d n_W = X_WB.linear().col(2);
  const Eigen::Vector3d p_WP = X_WB * Eigen::Vector3d(0, 0, box.getHalfExtentsWithMargin().z());
  const ContactBody& hull_body = plane_is_a ? body_b : body_a;
  // Each convex hull of the collider (a lone hull, or a compound's: one MuJoCo geom each).
  const btCollisionShape& shape = *hull.getCollisionShape();
  const Eigen::Isometry3d X_WC = to_eigen(hull.getWorldTransform());
  for (int part = 0; part < part_count(shape); ++part) {
    const ShapePart hull_part = shape_part(shape, X_WC, part);
    const btCollisionShape* child = hull_part.shape;
    if (child->getShapeType() != CONVEX_HULL_SHAPE_PROXYTYPE) continue;
    const Eigen::Isometry3d& X_WH = hull_part.X_WP;
    const int part_index = hull_part.index;
    const ContactGeom& hull_geom = hull_body.geom_of_part(part_index);
    // The hull's vertices (its shape's own, without Bullet's margin).
    const auto& hull_shape = static_cast<const btConvexHullShape&>(*child);
    scratch_vertices_.clear();
    for (int i = 0; i < hull_shape.getNumPoints(); ++i)
      scratch_vertices_.push_back(to_eigen(hull_shape.getUnscaledPoints()[i]));
    const double margin = std::max(plane_geom.material.margin_m, hull_geom.material.margin_m);
    const ContactPairParameters pair =
        mix_contact_materials(plane_is_a ? plane_geom.material : hull_geom.material,
                              plane_is_a ? hull_geom.material : plane_geom.material);
    plane_mesh_points(scratch_vertices_, X_WH, p_WP, n_W, margin, scratch_plane_points_);
    for (const PlaneMeshPoint& p : scratch_plane_points_) {
      // MuJoCo's contact point: the vertex moved half its distance towards the plane; the
      // normal from B into A.
      btManifoldPoint point;
      const Eigen::Vector3d p_WP_contact = p.p_WV - 0.5 * p.distance_m * n_W;
      point.m_positionWorldOnA = to_bullet(p_WP_contact);
      point.m_positionWorldOnB = to_bullet(p_WP_contact);
      point.m_normalWorldOnB = to_bullet(Eigen::Vector3d(plane_is_a ? -n_W : n_W));
      point.m_distance1 = p.distance_m;
      point.m_index0 = plane_is_a ? -1 : part_index;
      point.m_index1 = plane_is_a ? part_index : -1;
      // The warm start's key: the point in A's frame (the hull's vertex, or its spot on the
      // plane).
      point.m_localPointA =
          to_bullet(Eigen::Vector3d(plane_is_a ? Eigen::Vector3d(X_WB.inverse() * p_WP_contact)
                                               : Eigen::Vector3d(X_WC.inverse() * p.p_WV)));
      add_contact(object_a, object_b, a, b, pair,
                  plane_geom.inverse_weight + hull_geom.inverse_weight, p.distance_m - margin,
                  point, info);
    }
  }
}

void MujocoContactSolver::add_convex_contacts(btCollisionObject* object_a,
                                              btCollisionObject* object_b,
                                              const ContactBody& body_a, const ContactBody& body_b,
                                              const RowSide& a, const RowSide& b,
                                              const btContactSolverInfo& info) {
  // MuJoCo orders a pair by geom type: the cylinder is geom 1, each box geom 2.
  const bool cylinder_is_a = is_z_cylinder(*object_a->getCollisionShape());
  const btCollisionObject& cylinder = cylinder_is_a ? *object_a : *object_b;
  const btCollisionObject& boxes = cylinder_is_a ? *object_b : *object_a;
  const ContactBody& cylinder_body = cylinder_is_a ? body_a : body_b;
  const ContactBody& boxes_body = cylinder_is_a ? body_b : body_a;
  const ContactGeom& cylinder_geom = cylinder_body.geom;
  // The geoms' sizes are MuJoCo's: Bullet's shapes are grown by their geom's margin.
  const auto& cylinder_shape = static_cast<const btCylinderShape&>(*cylinder.getCollisionShape());
  const btVector3 cylinder_extents = cylinder_shape.getHalfExtentsWithMargin();
  MujocoConvexGeom geom1;
  geom1.kind = MujocoConvexGeom::Kind::kCylinder;
  const Eigen::Isometry3d X_WCyl = to_eigen(cylinder.getWorldTransform());
  geom1.R_WG = X_WCyl.linear();
  geom1.p_WG = X_WCyl.translation();
  geom1.size = Eigen::Vector3d(cylinder_extents.x(), cylinder_extents.z(), 0.0) -
               Eigen::Vector3d(1, 1, 0) * cylinder_geom.material.margin_m;
  const btCollisionShape& shape = *boxes.getCollisionShape();
  const Eigen::Isometry3d X_WO = to_eigen(boxes.getWorldTransform());
  for (int part = 0; part < part_count(shape); ++part) {
    const ShapePart box_part = shape_part(shape, X_WO, part);
    const auto& box = static_cast<const btBoxShape&>(*box_part.shape);
    const int part_index = box_part.index;
    const ContactGeom& box_geom = boxes_body.geom_of_part(part_index);
    const Eigen::Isometry3d& X_WB = box_part.X_WP;
    MujocoConvexGeom geom2;
    geom2.kind = MujocoConvexGeom::Kind::kBox;
    geom2.R_WG = X_WB.linear();
    geom2.p_WG = X_WB.translation();
    geom2.size = to_eigen(box.getHalfExtentsWithMargin()).array() - box_geom.material.margin_m;
    const double margin = std::max(cylinder_geom.material.margin_m, box_geom.material.margin_m);
    const std::optional<MujocoConvexContact> contact = mujoco_convex_contact(geom1, geom2, margin);
    if (!contact) continue;
    // The point; the normal from B into A (MuJoCo's points from the cylinder to the box).
    btManifoldPoint point;
    point.m_positionWorldOnA = to_bullet(contact->p_WC);
    point.m_positionWorldOnB = to_bullet(contact->p_WC);
    point.m_normalWorldOnB =
        to_bullet(Eigen::Vector3d(cylinder_is_a ? -contact->normal_W : contact->normal_W));
    point.m_distance1 = contact->distance_m;
    point.m_index0 = cylinder_is_a ? -1 : part_index;
    point.m_index1 = cylinder_is_a ? part_index : -1;
    // The warm start's key: the point in A's frame.
    point.m_localPointA = to_bullet(
        Eigen::Vector3d(to_eigen(object_a->getWorldTransform()).inverse() * contact->p_WC));
    const ContactGeom& geom_a = cylinder_is_a ? cylinder_geom : box_geom;
    const ContactGeom& geom_b = cylinder_is_a ? box_geom : cylinder_geom;
    add_contact(object_a, object_b, a, b, mix_contact_materials(geom_a.material, geom_b.material),
                geom_a.inverse_weight + geom_b.inverse_weight, contact->distance_m - margin, point,
                info);
  }
}

void MujocoContactSolver::add_contact(const btCollisionObject* object_a,
                                      const btCollisionObject* object_b, const RowSide& a,
                                      const RowSide& b, const ContactPairParameters& pair,
                                      double inverse_weight, double r, const btManifoldPoint& point,
                                      const btContactSolverInfo& info) {
  // MuJoCo's contact: the point midway between the two surfaces, the normal (here from B into
  // A, so that the row velocity is positive when the bodies separate) and its tangent frame.
  const btVector3 p_WC = 0.5 * (point.getPositionWorldOnA() + point.getPositionWorldOnB());
  const btVector3 normal_W = point.m_normalWorldOnB;
  const std::array<Eigen::Vector3d, 2> tangents = contact_frame_tangents(to_eigen(normal_W));

  const double d = pair.soft.impedance(r);
  const double regulariser = pyramid_edge_regulariser(pair, d, inverse_weight);
  const double damping = pair.soft.damping();
  const double a_ref_position = -pair.soft.stiffness() * d * r;
  const int first_row = m_multiBodyNormalContactConstraints.size();
  for (int k = 0; k < pyramid_edge_count(pair.condim); ++k) {
    const PyramidEdge edge = pyramid_edge(pair, k, to_eigen(normal_W), tangents);
    add_edge_row(a, b, p_WC, to_bullet(edge.linear), to_bullet(edge.angular), regulariser, damping,
                 a_ref_position, info);
  }

  // The contact's record, and its edges started from the same point's impulses of the previous
  // substep, if it had one with as many edges.
  ContactRecord contact;
  contact.object_a = object_a;
  contact.object_b = object_b;
  contact.part_a = point.m_index0;
  contact.part_b = point.m_index1;
  contact.p_AC = point.m_localPointA;
  contact.first_row = first_row - bullet_normal_row_count_;
  contact.row_count = m_multiBodyNormalContactConstraints.size() - first_row;
  contact.r = r;
  contact.p_WC = p_WC;
  contact.normal_W = normal_W;
  contact.normal_force_N = 0.0;
  if (const ContactRecord* previous = previous_contact(contact);
      previous != nullptr && previous->row_count == contact.row_count)
    for (int k = 0; k < contact.row_count; ++k)
      warm_start_row(m_multiBodyNormalContactConstraints[first_row + k],
                     previous_impulses_[previous->first_row + k]);
  contacts_.push_back(contact);
}

void MujocoContactSolver::add_edge_row(const RowSide& a, const RowSide& b, const btVector3& p_WC,
                                       const btVector3& linear_W, const btVector3& angular_W,
                                       double regulariser, double damping, double a_ref_position,
                                       const btContactSolverInfo& info) {
  btMultiBodySolverConstraint& row = m_multiBodyNormalContactConstraints.expandNonInitializing();
  row.m_orgConstraint = nullptr;
  row.m_orgDofIndex = -1;
  row.m_originalContactPoint = nullptr;
  row.m_frictionIndex = m_multiBodyNormalContactConstraints.size() - 1;
  row.m_overrideNumSolverIterations = -1;
  row.m_friction = 0;
  row.m_appliedImpulse = 0;
  row.m_appliedPushImpulse = 0;
  row.m_lowerLimit = 0;  // an edge only pushes
  row.m_upperLimit = SIMD_INFINITY;
  row.m_rhsPenetration = 0;
  row.m_solverBodyIdA = a.solver_body;
  row.m_solverBodyIdB = b.solver_body;
  row.m_multiBodyA = a.multibody;
  row.m_multiBodyB = b.multibody;
  row.m_linkA = a.link;
  row.m_linkB = b.link;

  const SideTerms terms_a = fill_side(row, a, true, p_WC, linear_W, angular_W);
  const SideTerms terms_b = fill_side(row, b, false, p_WC, linear_W, angular_W);
  const double inverse_mass = terms_a.inverse_mass + terms_b.inverse_mass;
  if (!(inverse_mass > 0)) {  // nothing moves along this edge
    row.m_jacDiagABInv = 0;
    row.m_rhs = 0;
    row.m_cfm = 0;
    return;
  }
  // MuJoCo's soft row: (A + R) f = v + dt a_ref - J v_free,  a_ref = -b v - k d r.
  const double start_velocity = terms_a.start_velocity + terms_b.start_velocity;
  const double solver_velocity = terms_a.solver_velocity + terms_b.solver_velocity;
  const double target_velocity =
      start_velocity + info.m_timeStep * (-damping * start_velocity + a_ref_position);
  const double inverse = 1.0 / (inverse_mass + regulariser);
  row.m_jacDiagABInv = inverse;
  row.m_rhs = (target_velocity - solver_velocity) * inverse;
  row.m_cfm = regulariser * inverse;
}

MujocoContactSolver::SideTerms MujocoContactSolver::fill_side(btMultiBodySolverConstraint& row,
                                                              const RowSide& side, bool is_a,
                                                              const btVector3& p_WC,
                                                              const btVector3& linear_W,
                                                              const btVector3& angular_W) {
  const btScalar sign = is_a ? 1 : -1;
  const btVector3 linear = sign * linear_W;
  const btVector3 angular = sign * angular_W;
  SideTerms terms;

  if (btMultiBody* multibody = side.multibody) {
    // A multibody link: a generalised Jacobian and its M^-1 J^T, in the solver's arrays.
    const int ndof = multibody->getNumDofs() + 6;
    int velocity_index = multibody->getCompanionId();
    if (velocity_index < 0) {
      velocity_index = m_data.m_deltaVelocities.size();
      multibody->setCompanionId(velocity_index);
      m_data.m_deltaVelocities.resize(velocity_index + ndof);
    }
    const int jacobian_index = m_data.m_jacobians.size();
    m_data.m_jacobians.resize(jacobian_index + ndof);
    m_data.m_deltaVelocitiesUnitImpulse.resize(jacobian_index + ndof);
    btScalar* jacobian = &m_data.m_jacobians[jacobian_index];
    btScalar* delta = &m_data.m_deltaVelocitiesUnitImpulse[jacobian_index];
    // The Jacobian and M^-1 J^T: MuJoCo's (M + A)^-1 J^T from the joint inertia's factor where
    // one is active, else Bullet's.
    const MujocoJointInertia* inertia = active_joint_inertia(multibody);
    if (inertia != nullptr)
      inertia->point_jacobian(side.link, p_WC, angular, linear, jacobian);
    else
      multibody->fillConstraintJacobianMultiDof(side.link, p_WC, angular, linear, jacobian,
                                                m_data.scratch_r, m_data.scratch_v,
                                                m_data.scratch_m);
    MujocoJointInertia::row_response(*multibody, inertia, jacobian, delta, m_data.scratch_r,
                                     m_data.scratch_v);
    const btScalar* qdot = multibody->getVelocityVector();
    const auto start = start_velocities_.find(multibody);
    const bool have_start =
        start != start_velocities_.end() && static_cast<int>(start->second.size()) == ndof;
    for (int i = 0; i < ndof; ++i) {
      terms.inverse_mass += jacobian[i] * delta[i];
      terms.solver_velocity += jacobian[i] * qdot[i];
      terms.start_velocity += jacobian[i] * (have_start ? start->second[i] : qdot[i]);
    }
    if (is_a) {
      row.m_deltaVelAindex = velocity_index;
      row.m_jacAindex = jacobian_index;
    } else {
      row.m_deltaVelBindex = velocity_index;
      row.m_jacBindex = jacobian_index;
    }
    return terms;
  }

  // A rigid body (or the fixed body): Bullet's solver-body terms.
  btSolverBody& body = m_tmpSolverBodyPool[side.solver_body];
  const btRigidBody* rigid = body.m_originalBody;
  const btVector3 r_W = p_WC - body.getWorldTransform().getOrigin();
  const btVector3 angular_jacobian = r_W.cross(linear) + angular;
  btVector3 angular_component(0, 0, 0);
  if (rigid != nullptr) {
    angular_component =
        rigid->getInvInertiaTensorWorld() * angular_jacobian * rigid->getAngularFactor();
    terms.inverse_mass =
        rigid->getInvMass() * linear.length2() + angular_jacobian.dot(angular_component);
    terms.start_velocity =
        linear.dot(body.m_linearVelocity) + angular_jacobian.dot(body.m_angularVelocity);
    terms.solver_velocity =
        linear.dot(body.m_linearVelocity + body.m_externalForceImpulse) +
        angular_jacobian.dot(body.m_angularVelocity + body.m_externalTorqueImpulse);
  }
  if (is_a) {
    row.m_contactNormal1 = linear;
    row.m_relpos1CrossNormal = angular_jacobian;
    row.m_angularComponentA = angular_component;
  } else {
    row.m_contactNormal2 = linear;
    row.m_relpos2CrossNormal = angular_jacobian;
    row.m_angularComponentB = angular_component;
  }
  return terms;
}

// ---------------------------------------------------------------------------------------------
// MuJoCo's armature in Bullet's rows
// ---------------------------------------------------------------------------------------------

void MujocoContactSolver::correct_rows(btAlignedObjectArray<btMultiBodySolverConstraint>& rows,
                                       int first) {
  if (joint_inertias_.empty()) return;
  for (int i = first; i < rows.size(); ++i) {
    btMultiBodySolverConstraint& row = rows[i];
    if (!(row.m_jacDiagABInv > 0)) continue;  // a disabled row
    // The robot's own rows (weld, limits, drives) are filled with the correction already.
    if (const auto* own = dynamic_cast<const RobotRowConstraint*>(row.m_orgConstraint);
        own != nullptr && own->rows_corrected())
      continue;
    double inverse_mass_change = 0.0;
    if (row.m_multiBodyA)
      inverse_mass_change +=
          correct_row_side(row, row.m_multiBodyA, row.m_jacAindex, row.m_deltaVelAindex);
    if (row.m_multiBodyB)
      inverse_mass_change +=
          correct_row_side(row, row.m_multiBodyB, row.m_jacBindex, row.m_deltaVelBindex);
    if (inverse_mass_change == 0.0) continue;
    // jacDiagABInv = 1 / (A + R); rhs and cfm (= R jacDiagABInv) scale with it.
    const double inverse = 1.0 / (1.0 / row.m_jacDiagABInv + inverse_mass_change);
    const double scale = inverse / row.m_jacDiagABInv;
    row.m_jacDiagABInv = inverse;
    row.m_rhs *= scale;
    row.m_rhsPenetration *= scale;
    row.m_cfm *= scale;
  }
}

double MujocoContactSolver::correct_row_side(btMultiBodySolverConstraint& row,
                                             btMultiBody* multibody, int jacobian_index,
                                             int velocity_index) {
  const MujocoJointInertia* inertia = active_joint_inertia(multibody);
  if (inertia == nullptr) return 0.0;
  const int ndof = multibody->getNumDofs() + 6;
  const btScalar* jacobian = &m_data.m_jacobians[jacobian_index];
  btScalar* delta = &m_data.m_deltaVelocitiesUnitImpulse[jacobian_index];
  scratch_delta_.assign(delta, delta + ndof);
  inertia->solve(jacobian, delta);
  double change = 0.0;
  for (int i = 0; i < ndof; ++i) {
    change += jacobian[i] * (delta[i] - scratch_delta_[i]);
    scratch_delta_[i] = delta[i] - scratch_delta_[i];  // now the delta's change
  }
  // A warm-start impulse was applied with the uncorrected delta: add the difference.
  if (row.m_appliedImpulse != 0) {
    multibody->applyDeltaVeeMultiDof2(scratch_delta_.data(), row.m_appliedImpulse);
    applyDeltaVee(scratch_delta_.data(), row.m_appliedImpulse, velocity_index, ndof);
  }
  return change;
}

// ---------------------------------------------------------------------------------------------
// Warm starting
// ---------------------------------------------------------------------------------------------

const MujocoContactSolver::ContactRecord* MujocoContactSolver::previous_contact(
    const ContactRecord& contact) const {
  const ContactRecord* best = nullptr;
  double best_distance2 = kWarmStartMatchDistance_m * kWarmStartMatchDistance_m;
  for (const ContactRecord& previous : previous_contacts_) {
    if (previous.object_a != contact.object_a || previous.object_b != contact.object_b ||
        previous.part_a != contact.part_a || previous.part_b != contact.part_b)
      continue;
    const double distance2 = (previous.p_AC - contact.p_AC).length2();
    if (distance2 < best_distance2) {
      best_distance2 = distance2;
      best = &previous;
    }
  }
  return best;
}

void MujocoContactSolver::warm_start_row(btMultiBodySolverConstraint& row, double impulse) {
  if (!(row.m_jacDiagABInv > 0) || !(impulse > 0)) return;
  row.m_appliedImpulse = impulse;
  // As Bullet warm-starts its own rows: the impulse's velocity change on both sides.
  apply_side_impulse(row.m_multiBodyA, row.m_jacAindex, row.m_deltaVelAindex, row.m_solverBodyIdA,
                     row.m_contactNormal1, row.m_angularComponentA, impulse);
  apply_side_impulse(row.m_multiBodyB, row.m_jacBindex, row.m_deltaVelBindex, row.m_solverBodyIdB,
                     row.m_contactNormal2, row.m_angularComponentB, impulse);
}

}  // namespace nsr::sim
