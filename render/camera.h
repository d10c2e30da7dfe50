#pragma once
// A look-at camera in MuJoCo's free-camera convention (distance, azimuth, elevation around a
// look-at point, world z up), its OpenGL matrices, and projection of world points to pixels.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace nsr::render {

// A perspective camera orbiting `lookat`. The viewing direction is
// (cos(el) cos(az), cos(el) sin(az), sin(el)) and the eye is `distance` behind the look-at
// point along it, as MuJoCo's mjvCamera.
struct Camera {
  double distance = 2.5;                                      // m, eye to look-at point
  double azimuth_deg = 132.0;                                 // about world z, from +x
  double elevation_deg = -14.0;                               // negative: looking down
  Eigen::Vector3d lookat = Eigen::Vector3d(1.3, 0.75, 0.55);  // m, in world
  double fovy_deg = 45.0;                                     // vertical field of view
  double near_m = 0.01;                                       // near clip plane
  double far_m = 50.0;                                        // far clip plane

  // The named camera: "default" (the Fetch tasks' MuJoCo view), "front", "side" or "top";
  // throws std::invalid_argument listing the names otherwise ("unknown camera 'moon' (known:
  // default, front, side, top)").
  static Camera named(const std::string& name);
  // The names accepted by named().
  static std::vector<std::string> names();

  // Unit viewing direction in world.
  Eigen::Vector3d forward() const;
  // Eye position in world (m).
  Eigen::Vector3d eye() const;
  // World-to-camera matrix (OpenGL: camera looks along -z, y up).
  Eigen::Matrix4d view_matrix() const;
  // Perspective projection for width / height `aspect` (OpenGL clip space).
  Eigen::Matrix4d projection_matrix(double aspect) const;

  // Pixel coordinates (x right, y down from the top row; pixel centres at +0.5) where the world
  // point projects in a width x height image; empty when it is behind the eye or outside the
  // image.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_W, int width, int height) const;
};

}  // namespace nsr::render
