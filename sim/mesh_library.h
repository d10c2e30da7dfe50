#pragma once
// Triangle meshes read from disk with assimp, loaded once per path and shared.

#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace nsr::sim {

// A triangle mesh in its file's coordinates (metres).
struct TriangleMesh {
  std::string path;                                            // the file it came from
  std::vector<Eigen::Vector3d> vertices;                       // vertex positions
  std::vector<std::array<int, 3>> triangles;                   // vertex indices, counter-clockwise
  Eigen::Vector3d bounding_box_min = Eigen::Vector3d::Zero();  // axis-aligned bounds
  Eigen::Vector3d bounding_box_max = Eigen::Vector3d::Zero();
};

// Loads meshes (OBJ, STL, PLY, ... anything assimp reads) and keeps them by path. Thread-safe.
class MeshLibrary {
 public:
  // The process-wide library: each file is read once however many robots are built.
  static MeshLibrary& shared();

  // Returns the mesh at `path`, loading it on first use. Throws std::runtime_error naming the
  // file if it is missing, unreadable, or has no triangles.
  std::shared_ptr<const TriangleMesh> load(const std::string& path);

  // Number of distinct meshes loaded so far.
  int size() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes_;
};

}  // namespace nsr::sim
