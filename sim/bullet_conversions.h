#pragma once
// Conversions between Eigen (the project's math types) and Bullet's LinearMath types.

#include <LinearMath/btTransform.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace nsr::sim {

// Eigen vector -> Bullet vector.
inline btVector3 to_bullet(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

// Bullet vector -> Eigen vector.
inline Eigen::Vector3d to_eigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// Eigen quaternion (w, x, y, z) -> Bullet quaternion (x, y, z, w).
inline btQuaternion to_bullet(const Eigen::Quaterniond& q) {
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

// Bullet quaternion -> Eigen quaternion.
inline Eigen::Quaterniond to_eigen(const btQuaternion& q) {
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
}

// Eigen rotation matrix -> Bullet matrix.
inline btMatrix3x3 to_bullet(const Eigen::Matrix3d& R) {
  return btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                     R(2, 2));
}

// Bullet matrix -> Eigen rotation matrix.
inline Eigen::Matrix3d to_eigen(const btMatrix3x3& R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R[i][j];
  return out;
}

// Eigen rigid transform -> Bullet transform.
inline btTransform to_bullet(const Eigen::Isometry3d& X) {
  return btTransform(to_bullet(Eigen::Matrix3d(X.linear())),
                     to_bullet(Eigen::Vector3d(X.translation())));
}

// Bullet transform -> Eigen rigid transform.
inline Eigen::Isometry3d to_eigen(const btTransform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = to_eigen(X.getBasis());
  out.translation() = to_eigen(X.getOrigin());
  return out;
}

}  // namespace nsr::sim
