#include "sim/urdf_loader.h"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "sim/bullet_conversions.h"
#include "sim/joint_limit_constraint.h"
#include "sim/mesh_library.h"
#include "sim/mujoco_contact_solver.h"
#include "sim/printable_text.h"

namespace nsr::sim {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// urdfdom helpers
// ---------------------------------------------------------------------------------------------

// Collects urdfdom's console messages during a parse, so that errors can name what failed.
class CapturedParserLog : public console_bridge::OutputHandler {
 public:
  CapturedParserLog() { console_bridge::useOutputHandler(this); }
  ~CapturedParserLog() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty())
      first_error = text;
  }
  std::string first_error;  // the first error urdfdom reported
};

// urdf::Pose -> Eigen.
Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  double w, x, y, z;
  pose.rotation.getQuaternion(x, y, z, w);
  X.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

Eigen::Vector3d to_eigen(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

// ---------------------------------------------------------------------------------------------
// Build data: one Body per Bullet link (plus the base), with merged fixed children
// ---------------------------------------------------------------------------------------------

// Mass properties accumulated about the body frame L (the frame of its primary URDF link).
struct MassProperties {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();     // sum m_i c_i (in L)
  Eigen::Matrix3d inertia_about_L = Eigen::Matrix3d::Zero();  // sum of inertias about L's origin

  // Adds a point-mass-with-inertia: mass m, centre c (in L), inertia I_c about c, in L's axes.
  void add(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_c) {
    mass += m;
    first_moment += m * c;
    inertia_about_L +=
        I_c + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
};

// A collision element attached to a body.
struct CollisionElement {
  std::string link_name;
  GeometryInfo geometry;
  Eigen::Isometry3d X_LG;  // geometry G in the body frame L
};

// One body of the multibody under construction.
struct Body {
  std::string primary_link;            // the URDF link whose frame is the body frame L
  int parent_body = -1;                // -1 for the base
  const urdf::Joint* joint = nullptr;  // the moving joint into this body (nullptr for base)
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  // joint frame in parent body frame
  MassProperties mass_properties;
  std::vector<CollisionElement> collisions;
  std::vector<std::pair<std::string, Eigen::Isometry3d>> frames;  // URDF links, X_LF
  std::vector<std::pair<int, VisualInfo>> visuals;                // index into frames, visual
  // Filled when the Bullet body is made:
  Eigen::Isometry3d X_LI = Eigen::Isometry3d::Identity();  // inertial frame I in L
  Eigen::Vector3d principal_moments = Eigen::Vector3d::Zero();
};

// The loader's state for one URDF file.
class Loader {
 public:
  Loader(std::string urdf_path, PhysicsWorld& world, MeshLibrary& meshes,
         const UrdfLoadOptions& options)
      : path_(std::move(urdf_path)), world_(world), meshes_(meshes), options_(options) {}

  std::unique_ptr<RobotModel> load();

 private:
  // Throws "FILE: ELEMENT: WHAT" on one line: names and file names from the URDF may hold
  // control characters (found by fuzzing), written as \n, \r, \t or \xNN.
  [[noreturn]] void fail(const std::string& element, const std::string& what) const {
    throw std::runtime_error(printable_text(path_ + ": " + element + ": " + what));
  }
  urdf::ModelInterfaceSharedPtr parse() const;
  // Throws when the <joint>s of the document close a loop of links (a link its own ancestor),
  // before urdfdom sees them: urdfdom rejects such a file but leaks its links, whose shared
  // pointers then form a cycle (found by fuzzing).
  void check_joints_form_no_loop(const TiXmlDocument& document) const;
  void collect(const urdf::Link& link, int body, const Eigen::Isometry3d& X_LF);
  void add_link_contents(const urdf::Link& link, int body, const Eigen::Isometry3d& X_LF);
  GeometryInfo geometry_of(const urdf::Geometry& geometry, const std::string& element) const;
  std::string resolve_mesh_path(const std::string& filename, const std::string& element) const;
  void compute_inertial_frame(Body& body, const std::string& element) const;
  // The Bullet shape of an element; a mesh's hull vertices are moved by X_SG (shape frame S <-
  // geometry frame G; primitives ignore it and are placed by their compound).
  std::unique_ptr<btCollisionShape> make_shape(const CollisionElement& element,
                                               const Eigen::Isometry3d& X_SG);
  btMultiBody* build_multibody(RobotModel& model);
  // A collider that takes part in MuJoCo's contacts: its Bullet link, its geoms' materials and
  // the URDF links they come from (the body's own link first, then one per compound part).
  struct MujocoCollider {
    btMultiBodyLinkCollider* collider;
    int link;
    ContactBody body;
    std::vector<std::string> geom_links;
  };
  // Registers the colliders with the world's MuJoCo contacts, with their bodies' invweight0.
  void register_mujoco_contacts(RobotModel& model, std::vector<MujocoCollider>& colliders);
  // The first bodies: the root link's, or with options_.base_slide_joints a massless fixed root
  // and MuJoCo's three base slides; returns the index of the body the root link is on.
  int add_base_bodies(const urdf::Link& root);
  // Adds body b's frames and visuals to the model, and its joint (with its limit constraint).
  void add_frames_visuals_and_joint(RobotModel& model, btMultiBody& multibody, std::size_t b);
  // Makes body b's collider (nullptr for a body without collision elements) and adds it to the
  // world and the model; a collider with MuJoCo contacts is also appended to mujoco_colliders.
  btMultiBodyLinkCollider* add_collider(RobotModel& model, btMultiBody& multibody, std::size_t b,
                                        std::vector<MujocoCollider>& mujoco_colliders);
  // Excludes parent-child bodies' colliders from colliding, then options_'s named pairs.
  void exclude_collision_pairs(
      const RobotModel& model, const std::vector<btMultiBodyLinkCollider*>& collider_of_body,
      const std::map<std::string, const btCollisionObject*>& collider_of_link);

  std::string path_;
  PhysicsWorld& world_;
  MeshLibrary& meshes_;
  const UrdfLoadOptions& options_;
  std::vector<Body> bodies_;
  std::vector<std::shared_ptr<urdf::Joint>> base_slides_;  // options_.base_slide_joints only
};

// ---------------------------------------------------------------------------------------------
// Parsing and validation
// ---------------------------------------------------------------------------------------------

urdf::ModelInterfaceSharedPtr Loader::parse() const {
  std::ifstream file(path_);
  if (!file) throw std::runtime_error(path_ + ": cannot open URDF file");
  std::stringstream text;
  text << file.rdbuf();

  // urdfdom drops the XML parser's position; parse once ourselves to report it.
  TiXmlDocument document;
  document.Parse(text.str().c_str());
  if (document.Error())
    throw std::runtime_error(path_ + ": line " + std::to_string(document.ErrorRow()) + ", column " +
                             std::to_string(document.ErrorCol()) +
                             ": malformed XML: " + document.ErrorDesc());

  check_joints_form_no_loop(document);

  CapturedParserLog log;
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
  if (!model) {
    std::string reason = log.first_error.empty() ? "not a valid URDF" : log.first_error;
    // urdfdom's messages may span lines; keep the error on one line.
    for (char& c : reason)
      if (c == '\n' || c == '\r') c = ' ';
    throw std::runtime_error(path_ + ": " + reason);
  }
  return model;
}

void Loader::check_joints_form_no_loop(const TiXmlDocument& document) const {
  const TiXmlElement* robot = document.RootElement();
  if (!robot) return;  // urdfdom reports it
  // The <parent link> and <child link> of each joint (the first parent of each child).
  struct Edge {
    std::string joint, parent, child;
  };
  std::vector<Edge> edges;
  std::map<std::string, std::string> parent_of;
  for (const TiXmlElement* joint = robot->FirstChildElement("joint"); joint;
       joint = joint->NextSiblingElement("joint")) {
    const TiXmlElement* parent = joint->FirstChildElement("parent");
    const TiXmlElement* child = joint->FirstChildElement("child");
    const char* parent_link = parent ? parent->Attribute("link") : nullptr;
    const char* child_link = child ? child->Attribute("link") : nullptr;
    if (!parent_link || !child_link) continue;  // urdfdom reports it
    const char* name = joint->Attribute("name");
    edges.push_back({name ? name : "", parent_link, child_link});
    parent_of.emplace(child_link, parent_link);
  }
  for (const Edge& edge : edges) {
    // Up from the parent: reaching the child closes a loop.
    std::string link = edge.parent;
    for (std::size_t step = 0; step <= edges.size(); ++step) {
      if (link == edge.child)
        fail("joint '" + edge.joint + "'",
             "link '" + edge.child + "' would be its own ancestor (the joints form a loop)");
      const auto up = parent_of.find(link);
      if (up == parent_of.end()) break;
      link = up->second;
    }
  }
}

std::string Loader::resolve_mesh_path(const std::string& filename,
                                      const std::string& element) const {
  const fs::path urdf_dir = fs::absolute(fs::path(path_)).parent_path();
  fs::path resolved;
  const std::string package_prefix = "package://";
  if (filename.rfind(package_prefix, 0) == 0) {
    const std::string rest = filename.substr(package_prefix.size());
    const auto slash = rest.find('/');
    if (slash == std::string::npos) fail(element, "malformed package path '" + filename + "'");
    const std::string package = rest.substr(0, slash);
    auto found = options_.package_directories.find(package);
    const fs::path package_dir = found != options_.package_directories.end()
                                     ? fs::path(found->second)
                                     : urdf_dir.parent_path();
    resolved = package_dir / rest.substr(slash + 1);
  } else if (filename.rfind("file://", 0) == 0) {
    resolved = filename.substr(7);
  } else {
    resolved = fs::path(filename).is_absolute() ? fs::path(filename) : urdf_dir / filename;
  }
  resolved = resolved.lexically_normal();
  std::error_code error;  // e.g. a name too long: a missing mesh too (found by fuzzing)
  if (!fs::is_regular_file(resolved, error))
    fail(element, "mesh file not found: '" + filename + "' (looked for " + resolved.string() + ")");
  return resolved.string();
}

GeometryInfo Loader::geometry_of(const urdf::Geometry& geometry, const std::string& element) const {
  GeometryInfo info;
  switch (geometry.type) {
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(geometry);
      info.kind = GeometryInfo::Kind::kMesh;
      info.mesh_path = resolve_mesh_path(mesh.filename, element);
      info.mesh_scale = to_eigen(mesh.scale);
      try {
        meshes_.load(info.mesh_path);  // validates: readable, has triangles
      } catch (const std::exception& error) {
        fail(element, error.what());
      }
      break;
    }
    case urdf::Geometry::BOX: {
      info.kind = GeometryInfo::Kind::kBox;
      info.box_size = to_eigen(static_cast<const urdf::Box&>(geometry).dim);
      if ((info.box_size.array() <= 0).any()) fail(element, "box size must be positive");
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
      info.kind = GeometryInfo::Kind::kCylinder;
      info.radius = cylinder.radius;
      info.length = cylinder.length;
      if (info.radius <= 0 || info.length <= 0) fail(element, "cylinder size must be positive");
      break;
    }
    case urdf::Geometry::SPHERE: {
      info.kind = GeometryInfo::Kind::kSphere;
      info.radius = static_cast<const urdf::Sphere&>(geometry).radius;
      if (info.radius <= 0) fail(element, "sphere radius must be positive");
      break;
    }
  }
  return info;
}

// ---------------------------------------------------------------------------------------------
// Tree walk: split the URDF tree into bodies at moving joints
// ---------------------------------------------------------------------------------------------

void Loader::add_link_contents(const urdf::Link& link, int body_index,
                               const Eigen::Isometry3d& X_LF) {
  Body& body = bodies_[body_index];
  const std::string element = "link '" + link.name + "'";
  const int frame_slot = static_cast<int>(body.frames.size());
  body.frames.emplace_back(link.name, X_LF);

  if (auto override_it = options_.inertial_overrides.find(link.name);
      override_it != options_.inertial_overrides.end()) {
    const InertialOverride& inertial = override_it->second;
    if (!(inertial.mass_kg > 0.0)) fail(element, "non-positive mass in the inertial override");
    const Eigen::Matrix3d R = X_LF.linear();
    body.mass_properties.add(inertial.mass_kg, X_LF * inertial.p_LC,
                             R * inertial.I_C * R.transpose());
  } else if (link.inertial) {
    const urdf::Inertial& inertial = *link.inertial;
    if (!(inertial.mass > 0.0)) {
      std::ostringstream value;
      value << inertial.mass;
      fail(element, "non-positive mass " + value.str() + " in <inertial>");
    }
    Eigen::Matrix3d I;
    I << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy, inertial.iyz,
        inertial.ixz, inertial.iyz, inertial.izz;
    // Validate the tensor as a rigid body's: positive moments obeying the triangle inequality.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(I);
    const Eigen::Vector3d moments = eigen.eigenvalues();
    const double tolerance = 1e-12 + 1e-9 * moments.cwiseAbs().maxCoeff();
    if ((moments.array() <= 0).any() || moments(0) + moments(1) < moments(2) - tolerance)
      fail(element,
           "inertia tensor is not a rigid body's (principal moments must be positive "
           "and satisfy the triangle inequality)");
    const Eigen::Isometry3d X_LC = X_LF * to_isometry(inertial.origin);
    const Eigen::Matrix3d R = X_LC.linear();
    body.mass_properties.add(inertial.mass, X_LC.translation(), R * I * R.transpose());
  }

  for (const auto& visual : link.visual_array) {
    if (!visual || !visual->geometry) continue;
    VisualInfo info;
    info.X_FV = to_isometry(visual->origin);
    info.geometry = geometry_of(*visual->geometry, element + " <visual>");
    if (visual->material) {
      const urdf::Color& c = visual->material->color;
      info.rgba = Eigen::Vector4d(c.r, c.g, c.b, c.a);
    }
    body.visuals.emplace_back(frame_slot, info);
  }
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    CollisionElement element_info;
    element_info.link_name = link.name;
    element_info.geometry = geometry_of(*collision->geometry, element + " <collision>");
    element_info.X_LG = X_LF * to_isometry(collision->origin);
    body.collisions.push_back(std::move(element_info));
  }
}

void Loader::collect(const urdf::Link& link, int body_index, const Eigen::Isometry3d& X_LF) {
  add_link_contents(link, body_index, X_LF);
  for (std::size_t i = 0; i < link.child_joints.size(); ++i) {
    const urdf::Joint& joint = *link.child_joints[i];
    const urdf::Link& child_link = *link.child_links[i];
    const std::string element = "joint '" + joint.name + "'";
    Eigen::Isometry3d X_FJ = to_isometry(joint.parent_to_joint_origin_transform);
    if (auto origin = options_.joint_origin_overrides.find(joint.name);
        origin != options_.joint_origin_overrides.end())
      X_FJ.translation() = origin->second;
    const Eigen::Vector3d axis = to_eigen(joint.axis);

    auto locked = options_.locked_joints.find(joint.name);
    const bool moving = joint.type == urdf::Joint::REVOLUTE ||
                        joint.type == urdf::Joint::CONTINUOUS ||
                        joint.type == urdf::Joint::PRISMATIC;
    if (!moving && joint.type != urdf::Joint::FIXED)
      fail(element, "unsupported joint type (floating and planar joints are not supported)");
    if (moving && axis.norm() < 1e-9) fail(element, "joint axis must be non-zero");

    if (!moving || locked != options_.locked_joints.end()) {
      // Merge the child link into this body, at the joint's (locked) position.
      Eigen::Isometry3d X_JC = Eigen::Isometry3d::Identity();
      if (moving) {
        const double q = locked->second;
        if (joint.type == urdf::Joint::PRISMATIC)
          X_JC.translation() = q * axis.normalized();
        else
          X_JC.linear() = Eigen::AngleAxisd(q, axis.normalized()).toRotationMatrix();
      }
      collect(child_link, body_index, X_LF * X_FJ * X_JC);
      continue;
    }

    // A moving joint starts a new body whose frame is the child link frame.
    Body child;
    child.primary_link = child_link.name;
    child.parent_body = body_index;
    child.joint = &joint;
    child.X_PJ = X_LF * X_FJ;
    bodies_.push_back(std::move(child));
    const int child_index = static_cast<int>(bodies_.size()) - 1;
    if (!child_link.inertial)
      fail("link '" + child_link.name + "'",
           "moved by joint '" + joint.name + "' but has no <inertial> (no mass)");
    collect(child_link, child_index, Eigen::Isometry3d::Identity());
  }
}

// ---------------------------------------------------------------------------------------------
// Mass properties -> principal inertial frame
// ---------------------------------------------------------------------------------------------

void Loader::compute_inertial_frame(Body& body, const std::string& element) const {
  MassProperties& mp = body.mass_properties;
  if (mp.mass <= 0.0) {  // only the fixed base and base slide bodies may be massless
    body.X_LI = Eigen::Isometry3d::Identity();
    body.principal_moments.setZero();
    return;
  }
  const Eigen::Vector3d c = mp.first_moment / mp.mass;
  Eigen::Matrix3d I_c =
      mp.inertia_about_L -
      mp.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());

  // Armature: a rotor inertia about the joint axis (a massless inertia, so no parallel-axis term).
  if (body.joint != nullptr) {
    auto armature = options_.joint_armature.find(body.joint->name);
    if (armature != options_.joint_armature.end()) {
      if (armature->second < 0) fail(element, "negative armature");
      if (body.joint->type == urdf::Joint::PRISMATIC)
        fail(element, "armature is only supported on revolute and continuous joints");
      const Eigen::Vector3d a = to_eigen(body.joint->axis).normalized();
      I_c += armature->second * a * a.transpose();
    }
  }

  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(0.5 * (I_c + I_c.transpose()));
  Eigen::Matrix3d R = eigen.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  body.X_LI = Eigen::Isometry3d::Identity();
  body.X_LI.linear() = R;
  body.X_LI.translation() = c;
  body.principal_moments = eigen.eigenvalues();
}

// ---------------------------------------------------------------------------------------------
// Bullet shapes and the multibody
// ---------------------------------------------------------------------------------------------

std::unique_ptr<btCollisionShape> Loader::make_shape(const CollisionElement& element,
                                                     const Eigen::Isometry3d& X_SG) {
  const GeometryInfo& g = element.geometry;
  const double margin = options_.collision_margin_m;
  std::unique_ptr<btCollisionShape> shape;
  switch (g.kind) {
    case GeometryInfo::Kind::kMesh: {
      const auto mesh = meshes_.load(g.mesh_path);
      auto hull = std::make_unique<btConvexHullShape>();
      for (const Eigen::Vector3d& p : mesh->vertices)
        hull->addPoint(to_bullet(Eigen::Vector3d(X_SG * p.cwiseProduct(g.mesh_scale))), false);
      hull->recalcLocalAabb();
      hull->optimizeConvexHull();  // keep only the hull's vertices
      shape = std::move(hull);
      break;
    }
    // Every shape is grown by the margin, as a hull is by Bullet's margin: Bullet's contact
    // distance is then MuJoCo's distance less the geom margin (contacts start at margin).
    case GeometryInfo::Kind::kBox:
      shape = std::make_unique<btBoxShape>(
          to_bullet(Eigen::Vector3d(0.5 * g.box_size.array() + margin)));
      break;
    case GeometryInfo::Kind::kCylinder:
      shape = std::make_unique<btCylinderShapeZ>(
          btVector3(g.radius + margin, g.radius + margin, 0.5 * g.length + margin));
      break;
    case GeometryInfo::Kind::kSphere:
      shape = std::make_unique<btSphereShape>(g.radius + margin);
      break;
  }
  shape->setMargin(margin);
  return shape;
}

btMultiBody* Loader::build_multibody(RobotModel& model) {
  const int n_links = static_cast<int>(bodies_.size()) - 1;
  const Body& base = bodies_[0];
  auto* multibody = new btMultiBody(n_links, base.mass_properties.mass,
                                    to_bullet(base.principal_moments), /*fixedBase=*/true,
                                    /*canSleep=*/false);

  for (int b = 1; b <= n_links; ++b) {
    const Body& body = bodies_[b];
    const Body& parent = bodies_[body.parent_body];
    const urdf::Joint& joint = *body.joint;
    const int link = b - 1;
    const int parent_link = body.parent_body - 1;

    // Bullet's link frames are the inertial frames. X_IpJ: joint frame in the parent's inertial
    // frame; X_IcL: this body's frame L in its own inertial frame (L = J at q = 0).
    const Eigen::Isometry3d X_IpJ = parent.X_LI.inverse() * body.X_PJ;
    const Eigen::Isometry3d X_IcL = body.X_LI.inverse();
    const Eigen::Quaterniond rot_parent_to_this(X_IcL.linear() * X_IpJ.linear().transpose());
    const Eigen::Vector3d axis_Ic = X_IcL.linear() * to_eigen(joint.axis).normalized();
    const btVector3 parent_com_to_pivot = to_bullet(Eigen::Vector3d(X_IpJ.translation()));
    const btVector3 pivot_to_com = to_bullet(Eigen::Vector3d(-X_IcL.translation()));
    const double mass = body.mass_properties.mass;
    const btVector3 moments = to_bullet(body.principal_moments);
    if (joint.type == urdf::Joint::PRISMATIC)
      multibody->setupPrismatic(link, mass, moments, parent_link, to_bullet(rot_parent_to_this),
                                to_bullet(axis_Ic), parent_com_to_pivot, pivot_to_com, true);
    else
      multibody->setupRevolute(link, mass, moments, parent_link, to_bullet(rot_parent_to_this),
                               to_bullet(axis_Ic), parent_com_to_pivot, pivot_to_com, true);
  }

  multibody->finalizeMultiDof();
  const Eigen::Isometry3d X_WI = options_.X_WRoot * base.X_LI;
  multibody->setBaseWorldTransform(to_bullet(X_WI));
  multibody->setLinearDamping(0.0);  // MuJoCo has no global damping
  multibody->setAngularDamping(0.0);
  multibody->setUseGyroTerm(true);
  multibody->setHasSelfCollision(options_.self_collision);
  multibody->setMaxAppliedImpulse(1e9);
  multibody->setMaxCoordinateVelocity(1e3);
  multibody->setCanSleep(false);
  model.set_multibody(multibody);
  model.set_base_transform(to_bullet(X_WI));  // remembered: set_joint_state restores it
  return multibody;
}

// ---------------------------------------------------------------------------------------------
// The whole load
// ---------------------------------------------------------------------------------------------

std::unique_ptr<RobotModel> Loader::load() {
  const urdf::ModelInterfaceSharedPtr urdf_model = parse();
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) fail("robot", "has no root link");
  for (const auto& [name, origin] : options_.joint_origin_overrides)
    if (!urdf_model->getJoint(name))
      fail("joint '" + name + "'", "origin override for a joint the URDF does not have");

  // The tree of bodies, each link merged into the body of the joint above it.
  const int root_body = add_base_bodies(*root);
  collect(*root, root_body, Eigen::Isometry3d::Identity());
  for (Body& body : bodies_) compute_inertial_frame(body, "link '" + body.primary_link + "'");

  auto model = std::make_unique<RobotModel>(world_, urdf_model->getName());
  btMultiBody* multibody = build_multibody(*model);

  // Frames, visuals, joints and colliders, body by body.
  std::map<std::string, const btCollisionObject*> collider_of_link;
  std::vector<btMultiBodyLinkCollider*> collider_of_body(bodies_.size(), nullptr);
  std::vector<MujocoCollider> mujoco_colliders;
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    add_frames_visuals_and_joint(*model, *multibody, b);
    collider_of_body[b] = add_collider(*model, *multibody, b, mujoco_colliders);
    if (collider_of_body[b] == nullptr) continue;
    for (const auto& [frame_name, X_LF] : bodies_[b].frames)
      collider_of_link[frame_name] = collider_of_body[b];
  }
  exclude_collision_pairs(*model, collider_of_body, collider_of_link);

  model->update_kinematics();
  register_mujoco_contacts(*model, mujoco_colliders);
  return model;
}

// ---------------------------------------------------------------------------------------------
// Its parts
// ---------------------------------------------------------------------------------------------

int Loader::add_base_bodies(const urdf::Link& root) {
  Body base;
  base.primary_link = root.name;
  if (!options_.base_slide_joints) {
    bodies_.push_back(std::move(base));
    return 0;
  }
  // A massless fixed root at X_WRoot, two massless slide bodies (x, y), then the root link on
  // the z slide: MuJoCo's three slide joints of one body.
  int root_body = 0;
  base.primary_link.clear();
  bodies_.push_back(std::move(base));
  for (int axis = 0; axis < 3; ++axis) {
    auto joint = std::make_shared<urdf::Joint>();
    joint->name = std::string("base_slide_") + "xyz"[axis];
    joint->type = urdf::Joint::PRISMATIC;
    joint->axis = urdf::Vector3(axis == 0, axis == 1, axis == 2);
    joint->dynamics = std::make_shared<urdf::JointDynamics>();
    joint->dynamics->damping = options_.base_slide_damping;
    base_slides_.push_back(joint);
    Body slide;
    slide.primary_link = axis < 2 ? joint->name : root.name;
    slide.parent_body = root_body;
    slide.joint = joint.get();
    bodies_.push_back(std::move(slide));
    root_body = static_cast<int>(bodies_.size()) - 1;
  }
  return root_body;
}

void Loader::add_frames_visuals_and_joint(RobotModel& model, btMultiBody& multibody,
                                          std::size_t b) {
  const Body& body = bodies_[b];
  const int link = static_cast<int>(b) - 1;
  const int first_frame = static_cast<int>(model.frames().size());
  for (const auto& [frame_name, X_LF] : body.frames)
    model.add_frame(FrameInfo{frame_name, link, body.X_LI.inverse() * X_LF});
  for (const auto& [frame_slot, visual] : body.visuals) {
    VisualInfo info = visual;
    info.frame = first_frame + frame_slot;
    model.add_visual(info);
  }
  if (body.joint == nullptr) return;

  const urdf::Joint& joint = *body.joint;
  JointInfo info;
  info.name = joint.name;
  info.type = joint.type == urdf::Joint::PRISMATIC    ? JointType::kPrismatic
              : joint.type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                                                      : JointType::kRevolute;
  info.bullet_link = link;
  info.velocity_index = 6 + multibody.getLink(link).m_dofOffset;
  if (joint.limits && info.type != JointType::kContinuous) {
    info.has_limits = true;
    info.lower = joint.limits->lower;
    info.upper = joint.limits->upper;
    info.effort = joint.limits->effort;
  }
  if (joint.dynamics) info.damping = joint.dynamics->damping;
  if (auto o = options_.joint_overrides.find(joint.name); o != options_.joint_overrides.end()) {
    if (!info.has_limits) fail("joint '" + joint.name + "'", "override of a joint without limits");
    info.lower = o->second.lower;
    info.upper = o->second.upper;
    info.damping = o->second.damping;
  }
  info.soft_limits = info.has_limits && options_.soft_limit_joints.count(joint.name) > 0;
  model.add_joint(info);
  if (info.has_limits) {
    if (info.lower > info.upper)
      fail("joint '" + joint.name + "'", "lower limit above upper limit");
    if (!info.soft_limits)
      model.add_constraint(
          new JointLimitConstraint(model, link, info.velocity_index, info.lower, info.upper));
  }
}

btMultiBodyLinkCollider* Loader::add_collider(RobotModel& model, btMultiBody& multibody,
                                              std::size_t b,
                                              std::vector<MujocoCollider>& mujoco_colliders) {
  const Body& body = bodies_[b];
  const int link = static_cast<int>(b) - 1;
  if (body.collisions.empty()) return nullptr;

  // One collider per body, its shapes placed relative to the inertial frame I: a lone mesh
  // becomes a convex hull with its vertices moved into I (no compound: compound pairs cost
  // Bullet several times more per substep); anything else a compound of its elements.
  const Eigen::Isometry3d X_IL = body.X_LI.inverse();
  btCollisionShape* shape = nullptr;
  if (body.collisions.size() == 1 &&
      body.collisions[0].geometry.kind == GeometryInfo::Kind::kMesh) {
    shape = world_.own_shape(make_shape(body.collisions[0], X_IL * body.collisions[0].X_LG));
  } else {
    auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false);
    for (const CollisionElement& element : body.collisions) {
      btCollisionShape* child =
          world_.own_shape(make_shape(element, Eigen::Isometry3d::Identity()));
      compound->addChildShape(to_bullet(Eigen::Isometry3d(X_IL * element.X_LG)), child);
    }
    shape = world_.own_shape(std::move(compound));
  }
  auto* collider = new btMultiBodyLinkCollider(&multibody, link);
  collider->setCollisionShape(shape);

  // Its surface: Bullet's friction and restitution, and MuJoCo's contact parameters.
  const SurfaceProperties& surface = options_.link_surfaces.count(body.primary_link)
                                         ? options_.link_surfaces.at(body.primary_link)
                                         : options_.default_surface;
  collider->setFriction(surface.sliding_friction);
  collider->setSpinningFriction(surface.torsional_friction_m);
  collider->setRollingFriction(surface.rolling_friction_m);
  collider->setRestitution(surface.restitution);
  if (surface.mujoco_contact) {
    // MuJoCo's parameters per geom: a compound's children keep their own links' materials.
    MujocoCollider entry{collider, link, {}, {}};
    entry.body.geom.material = *surface.mujoco_contact;
    entry.body.geom.box =
        body.collisions.size() == 1 && body.collisions[0].geometry.kind == GeometryInfo::Kind::kBox;
    entry.geom_links.push_back(body.primary_link);
    if (shape->isCompound()) {
      for (const CollisionElement& element : body.collisions) {
        auto it = options_.link_surfaces.find(element.link_name);
        const bool own = it != options_.link_surfaces.end() && it->second.mujoco_contact;
        entry.body.parts.push_back({own ? *it->second.mujoco_contact : *surface.mujoco_contact, 0.0,
                                    element.geometry.kind == GeometryInfo::Kind::kBox});
        entry.geom_links.push_back(element.link_name);
      }
    }
    mujoco_colliders.push_back(std::move(entry));
  }

  // Into the world: the fixed base is static and collides with moving things only.
  int group = btBroadphaseProxy::DefaultFilter;
  int mask = btBroadphaseProxy::AllFilter;
  if (link < 0) {
    group = btBroadphaseProxy::StaticFilter;
    mask = btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter;
    collider->setCollisionFlags(collider->getCollisionFlags() |
                                btCollisionObject::CF_STATIC_OBJECT);
    multibody.setBaseCollider(collider);
  } else {
    multibody.getLink(link).m_collider = collider;
  }
  world_.bullet_world().addCollisionObject(collider, group, mask);
  model.add_collider(collider, link);
  return collider;
}

void Loader::exclude_collision_pairs(
    const RobotModel& model, const std::vector<btMultiBodyLinkCollider*>& collider_of_body,
    const std::map<std::string, const btCollisionObject*>& collider_of_link) {
  for (std::size_t b = 1; b < bodies_.size(); ++b) {
    const btCollisionObject* child = collider_of_body[b];
    const btCollisionObject* parent = collider_of_body[bodies_[b].parent_body];
    if (child != nullptr && parent != nullptr) world_.exclude_collision_pair(child, parent);
  }
  for (const auto& [first, second] : options_.excluded_collision_pairs) {
    for (const std::string& name : {first, second})
      if (!model.has_frame(name)) fail("excluded collision pair", "no link named '" + name + "'");
    auto a = collider_of_link.find(first);
    auto b = collider_of_link.find(second);
    if (a != collider_of_link.end() && b != collider_of_link.end())
      world_.exclude_collision_pair(a->second, b->second);
  }
}

void Loader::register_mujoco_contacts(RobotModel& model, std::vector<MujocoCollider>& colliders) {
  btMultiBody& multibody = model.multibody();
  for (MujocoCollider& entry : colliders) {
    // MuJoCo's invweight0 of the body, at its centre of mass (a Bullet link's origin).
    const double inverse_weight =
        entry.link < 0
            ? 0.0
            : model.mujoco_inverse_weight(
                  entry.link,
                  nsr::sim::to_eigen(
                      multibody.getLink(entry.link).m_cachedWorldTransform.getOrigin()))[0];
    // The body's value, or a link's given one (geom_links: the body's link, then each part's).
    auto weight_of = [&](const std::string& link_name) {
      auto given = options_.contact_inverse_weights.find(link_name);
      return given != options_.contact_inverse_weights.end() ? given->second : inverse_weight;
    };
    entry.body.geom.inverse_weight = weight_of(entry.geom_links[0]);
    for (std::size_t i = 0; i < entry.body.parts.size(); ++i)
      entry.body.parts[i].inverse_weight = weight_of(entry.geom_links[i + 1]);
    world_.set_mujoco_contact(entry.collider, entry.body);
  }
}

}  // namespace

std::unique_ptr<RobotModel> load_urdf(const std::string& urdf_path, PhysicsWorld& world,
                                      MeshLibrary& meshes, const UrdfLoadOptions& options) {
  return Loader(urdf_path, world, meshes, options).load();
}

}  // namespace nsr::sim
