#pragma once
// An off-screen OpenGL 3.3 core context of OSMesa (Mesa's llvmpipe, on the CPU) with its own
// RGBA8 colour buffer, and the GL functions loaded from it. libOSMesa is not linked: the first
// context loads it (render/osmesa_library.h), so processes that never render never load it.

#include <memory>
#include <vector>

#include "render/gl_loader.h"

namespace nsr::render {

// One OSMesa context, current on the creating thread after construction (and after
// make_current). Not copyable; destroys the context on destruction.
class OsmesaContext {
 public:
  // Creates a core-profile context of OpenGL 3.3 or later with a width x height RGBA8 buffer
  // (24-bit depth) and makes it current; throws std::runtime_error with a one-line message when
  // libOSMesa cannot be loaded or OSMesa cannot create the context, or std::invalid_argument on a
  // size below 1.
  OsmesaContext(int width, int height);
  ~OsmesaContext();
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;

  // Makes this context current on the calling thread; throws std::runtime_error on failure.
  void make_current();

  // The GL functions of this context (include render/gl_api.h to call them).
  const GlApi& gl() const { return *gl_; }

  // Width of the context's own buffer (pixels).
  int width() const { return width_; }
  // Height of the context's own buffer (pixels).
  int height() const { return height_; }

 private:
  struct Handle;                       // the OSMesaContext (kept out of this header)
  std::unique_ptr<Handle> handle_;     // never null after construction
  std::vector<unsigned char> buffer_;  // width x height RGBA8, OSMesa's colour buffer
  int width_ = 0;
  int height_ = 0;
  std::shared_ptr<const GlApi> gl_;  // loaded after the context is current
};

}  // namespace nsr::render
