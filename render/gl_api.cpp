// The GL function loader (see gl_api.h).

#include "render/gl_api.h"

#include <stdexcept>
#include <string>

namespace nsr::render {

void GlApi::load(GlProcLoader loader) {
#define NSR_GL_LOAD(type, name)                      \
  name = reinterpret_cast<type>(loader("gl" #name)); \
  if (name == nullptr)                               \
    throw std::runtime_error("OpenGL: the context has no function gl" + std::string(#name));
  NSR_GL_FUNCTIONS(NSR_GL_LOAD)
#undef NSR_GL_LOAD
}

std::shared_ptr<const GlApi> load_gl_api(GlProcLoader loader) {
  auto api = std::make_shared<GlApi>();
  api->load(loader);
  return api;
}

}  // namespace nsr::render
