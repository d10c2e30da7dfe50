#pragma once
// The OSMesa functions render/ calls, taken at run time from libOSMesa (dlopen) on the first
// OsmesaContext, so that a process that never renders never loads Mesa and LLVM. This header
// brings OSMesa's (and with it GL/gl.h): include it only where GL/glcorearb.h is not needed.

#include <GL/osmesa.h>

namespace nsr::render {

// Pointers to OSMesa's functions; all non-null in the table osmesa_library() returns.
struct OsmesaLibrary {
  // Creates a context of the attributes given (format, depth bits, profile, GL version).
  decltype(&::OSMesaCreateContextAttribs) OSMesaCreateContextAttribs = nullptr;
  // Binds a context to a colour buffer and makes it current on the calling thread.
  decltype(&::OSMesaMakeCurrent) OSMesaMakeCurrent = nullptr;
  // Destroys a context.
  decltype(&::OSMesaDestroyContext) OSMesaDestroyContext = nullptr;
  // Looks up a GL function of the current context by name.
  decltype(&::OSMesaGetProcAddress) OSMesaGetProcAddress = nullptr;
};

// The process's OSMesa functions, loaded on the first call (thread-safe) from the soname of the
// libOSMesa built against (render/CMakeLists.txt reads it; Debian 12: libOSMesa.so.8). Throws
// std::runtime_error with one line ("cannot load libOSMesa.so.8 (needed to render): ...") when
// the library or one of the functions is missing; a later call tries again.
const OsmesaLibrary& osmesa_library();

}  // namespace nsr::render
