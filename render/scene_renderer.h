#pragma once
// Draws scene snapshots of sim/ off screen with OSMesa: Blinn-Phong lighting from one
// directional light plus ambient, a shadow map, sRGB output and a post-process anti-aliasing
// pass (FXAA-like), read back as RGB8.

#include <memory>
#include <string>
#include <unordered_map>

#include "render/camera.h"
#include "render/image.h"
#include "render/osmesa_context.h"
#include "sim/scene_snapshot.h"

namespace nsr::render {

// Renders snapshots of one scene: each mesh file is loaded (assimp) and uploaded once, by
// path, as are the unit box, cylinder and sphere; a frame only sets poses. Owns its OSMesa
// context; use it from one thread at a time. Frames of the same snapshot, camera and size are
// bit-identical.
class SceneRenderer {
 public:
  // Creates the context and the shaders; throws std::runtime_error when OSMesa or the shaders
  // fail.
  SceneRenderer();
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // The snapshot seen by `camera` in a width x height image (row 0 at the top). Throws
  // std::invalid_argument on a size below 1 or above the GL limit, std::runtime_error when a
  // mesh file cannot be loaded (naming it) or GL fails.
  Image render(const sim::SceneSnapshot& snapshot, const Camera& camera, int width, int height);
  // The same into `image` (resized as needed), which lets a caller reuse one image's memory for
  // every frame of a video.
  void render(const sim::SceneSnapshot& snapshot, const Camera& camera, int width, int height,
              Image& image);

  // Largest accepted width or height (the GL renderbuffer and texture limits, at most 16384).
  int max_size() const { return max_size_; }

 private:
  // The steps of a frame, in render's order (scene_renderer.cpp).
  // The shadow map and the frame's framebuffer at this image size (remade when it changes).
  void prepare_framebuffers(int width, int height);
  // Every visual's mesh, model matrix and world bounds (meshes load once), which ones cast
  // shadows, and the bounds of the scene and of the casters.
  void collect_visuals(const sim::SceneSnapshot& snapshot);
  // The light's orthographic view-projection, fitted to the casters across the light and the
  // whole scene along it.
  Eigen::Matrix4d light_view_projection() const;
  // The frame's triangles in world coordinates into the vertex and index buffers: the lit
  // pass's, front to back from the camera with the floor last, then the shadow pass's.
  void upload_triangles(const Camera& camera);
  // Pass 1 (depth from the light), pass 2 (lit) and the read-back into `image`.
  void draw_passes(const Camera& camera, int width, int height,
                   const Eigen::Matrix4d& light_view_projection, Image& image);

  struct Resources;                         // GL objects (shaders, meshes, framebuffers)
  std::unique_ptr<OsmesaContext> context_;  // first in, last out
  std::unique_ptr<Resources> resources_;
  int max_size_ = 0;
};

// Renders one snapshot with a fresh renderer (convenient, slower for many frames).
Image render_snapshot(const sim::SceneSnapshot& snapshot, const Camera& camera, int width,
                      int height);

}  // namespace nsr::render
