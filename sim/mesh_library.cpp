#include "sim/mesh_library.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>
#include <stdexcept>

namespace nsr::sim {
namespace {

// Appends the meshes of `node` and its children to `out`, with the node transforms applied.
void append_node_meshes(const aiScene& scene, const aiNode& node, const aiMatrix4x4& X_parent,
                        TriangleMesh& out) {
  const aiMatrix4x4 X = X_parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int first = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = X * mesh.mVertices[v];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      out.triangles.push_back({first + static_cast<int>(face.mIndices[0]),
                               first + static_cast<int>(face.mIndices[1]),
                               first + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    append_node_meshes(scene, *node.mChildren[c], X, out);
}

}  // namespace

MeshLibrary& MeshLibrary::shared() {
  static MeshLibrary library;
  return library;
}

int MeshLibrary::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(meshes_.size());
}

std::shared_ptr<const TriangleMesh> MeshLibrary::load(const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto found = meshes_.find(path); found != meshes_.end()) return found->second;
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("mesh file not found: " + path);

  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr)
    throw std::runtime_error("cannot read mesh " + path + ": " + importer.GetErrorString());

  auto mesh = std::make_shared<TriangleMesh>();
  mesh->path = path;
  append_node_meshes(*scene, *scene->mRootNode, aiMatrix4x4(), *mesh);
  if (mesh->triangles.empty()) throw std::runtime_error("mesh has no triangles: " + path);

  mesh->bounding_box_min = mesh->vertices.front();
  mesh->bounding_box_max = mesh->vertices.front();
  for (const Eigen::Vector3d& p : mesh->vertices) {
    mesh->bounding_box_min = mesh->bounding_box_min.cwiseMin(p);
    mesh->bounding_box_max = mesh->bounding_box_max.cwiseMax(p);
  }
  meshes_.emplace(path, mesh);
  return mesh;
}

}  // namespace nsr::sim
