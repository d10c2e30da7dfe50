// The OSMesa context (see osmesa_context.h), on the OSMesa functions of osmesa_library (libOSMesa
// loaded at run time by the first context). With osmesa_library, the only file that includes
// OSMesa's header (which brings GL/gl.h, incompatible with GL/glcorearb.h of gl_api.h).

#include "render/osmesa_context.h"

#include <stdexcept>
#include <string>

#include "render/osmesa_library.h"

namespace nsr::render {
namespace {

// OSMesaGetProcAddress in the shape of a GlProcLoader.
void* osmesa_proc(const char* name) {
  return reinterpret_cast<void*>(osmesa_library().OSMesaGetProcAddress(name));
}

}  // namespace

struct OsmesaContext::Handle {
  OSMesaContext context = nullptr;  // the OSMesa context
};

OsmesaContext::OsmesaContext(int width, int height)
    : handle_(std::make_unique<Handle>()), width_(width), height_(height) {
  if (width < 1 || height < 1)
    throw std::invalid_argument("OSMesa: the buffer size must be at least 1x1, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            24,
                            OSMESA_STENCIL_BITS,
                            0,
                            OSMESA_ACCUM_BITS,
                            0,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            3,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            3,
                            0};
  const OsmesaLibrary& osmesa = osmesa_library();  // loads libOSMesa on the first context
  handle_->context = osmesa.OSMesaCreateContextAttribs(attributes, nullptr);
  if (handle_->context == nullptr)
    throw std::runtime_error(
        "OSMesa: cannot create an OpenGL 3.3 core context (is Mesa's llvmpipe available?)");
  buffer_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4, 0);
  try {
    make_current();
    gl_ = load_gl_api(&osmesa_proc);
  } catch (...) {
    osmesa.OSMesaDestroyContext(handle_->context);
    throw;
  }
}

OsmesaContext::~OsmesaContext() {
  // A context exists only once osmesa_library() has loaded.
  if (handle_ && handle_->context) osmesa_library().OSMesaDestroyContext(handle_->context);
}

void OsmesaContext::make_current() {
  if (!osmesa_library().OSMesaMakeCurrent(handle_->context, buffer_.data(), GL_UNSIGNED_BYTE,
                                          width_, height_))
    throw std::runtime_error("OSMesa: cannot make the context current with a " +
                             std::to_string(width_) + "x" + std::to_string(height_) + " buffer");
}

}  // namespace nsr::render
