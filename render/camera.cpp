// The look-at camera (see camera.h).

#include "render/camera.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace nsr::render {
namespace {

// Radians of `deg` degrees.
double radians(double deg) { return deg * std::numbers::pi / 180.0; }

}  // namespace

Camera Camera::named(const std::string& name) {
  Camera camera;  // "default": the Fetch tasks' view in MuJoCo
  if (name == "default") return camera;
  if (name == "front") {  // from beyond the table, facing the robot
    camera.distance = 2.2;
    camera.azimuth_deg = 180.0;
    camera.elevation_deg = -20.0;
    camera.lookat = Eigen::Vector3d(1.0, 0.75, 0.55);
    return camera;
  }
  if (name == "side") {  // from the robot's right, the table and the robot side by side
    camera.distance = 2.4;
    camera.azimuth_deg = 90.0;
    camera.elevation_deg = -15.0;
    camera.lookat = Eigen::Vector3d(1.0, 0.75, 0.55);
    return camera;
  }
  if (name == "top") {  // straight down onto the table (robot at the image top)
    camera.distance = 2.0;
    camera.azimuth_deg = 180.0;
    camera.elevation_deg = -89.0;
    camera.lookat = Eigen::Vector3d(1.2, 0.75, 0.4);
    return camera;
  }
  std::string list;
  for (const std::string& known : names()) list += (list.empty() ? "" : ", ") + known;
  throw std::invalid_argument("unknown camera '" + name + "' (known: " + list + ")");
}

std::vector<std::string> Camera::names() { return {"default", "front", "side", "top"}; }

Eigen::Vector3d Camera::forward() const {
  const double az = radians(azimuth_deg);
  const double el = radians(elevation_deg);
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

Eigen::Vector3d Camera::eye() const { return lookat - distance * forward(); }

Eigen::Matrix4d Camera::view_matrix() const {
  const Eigen::Vector3d f = forward();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(f.dot(up)) > 0.9999) up = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d s = f.cross(up).normalized();  // camera x (right)
  const Eigen::Vector3d u = s.cross(f);                // camera y (up)
  const Eigen::Vector3d e = eye();
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.block<1, 3>(0, 0) = s.transpose();
  V.block<1, 3>(1, 0) = u.transpose();
  V.block<1, 3>(2, 0) = -f.transpose();
  V(0, 3) = -s.dot(e);
  V(1, 3) = -u.dot(e);
  V(2, 3) = f.dot(e);
  return V;
}

Eigen::Matrix4d Camera::projection_matrix(double aspect) const {
  const double t = 1.0 / std::tan(0.5 * radians(fovy_deg));
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = t / aspect;
  P(1, 1) = t;
  P(2, 2) = -(far_m + near_m) / (far_m - near_m);
  P(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  P(3, 2) = -1.0;
  return P;
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& p_W, int width,
                                               int height) const {
  const Eigen::Vector4d clip =
      projection_matrix(static_cast<double>(width) / height) * view_matrix() * p_W.homogeneous();
  if (clip.w() <= near_m) return std::nullopt;
  const Eigen::Vector2d ndc = clip.head<2>() / clip.w();
  const Eigen::Vector2d pixel(0.5 * (ndc.x() + 1.0) * width, 0.5 * (1.0 - ndc.y()) * height);
  if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() >= width || pixel.y() >= height)
    return std::nullopt;
  return pixel;
}

}  // namespace nsr::render
