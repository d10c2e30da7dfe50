#pragma once
// A read-only picture of the scene for the renderer: every visual with its geometry, world
// pose and colour. The renderer needs nothing of Bullet.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace nsr::sim {

// One thing to draw.
struct SceneVisual {
  enum class Kind { kMesh, kBox, kCylinder, kSphere };
  Kind kind = Kind::kBox;
  std::string mesh_path;                                   // kMesh: file to load (once, by path)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();         // kMesh: per-axis scale
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // kBox
  double radius = 0.0;                                     // kCylinder, kSphere
  double half_length = 0.0;                                // kCylinder, along its z
  Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();  // pose in world
  Eigen::Vector4d rgba{0.8, 0.8, 0.8, 1.0};
  std::string name;  // e.g. "table", "object", a link name
};

// The scene at one instant.
struct SceneSnapshot {
  std::vector<SceneVisual> visuals;
  double time_s = 0.0;  // simulated time
};

}  // namespace nsr::sim
