#pragma once
// Loading the GL functions without the GL headers (for osmesa_context.cpp, whose OSMesa header
// brings GL/gl.h, which cannot be combined with GL/glcorearb.h of gl_api.h).

#include <memory>

namespace nsr::render {

struct GlApi;

// Looks up one GL function by name in the current context (e.g. OSMesaGetProcAddress).
using GlProcLoader = void* (*)(const char* name);

// The functions of the current context; throws std::runtime_error naming the first missing one.
std::shared_ptr<const GlApi> load_gl_api(GlProcLoader loader);

}  // namespace nsr::render
