// The OSMesa functions loaded at run time (see osmesa_library.h).

#include "render/osmesa_library.h"

#include "render/shared_library.h"

// The soname dlopen'ed: the one of the libOSMesa built against (render/CMakeLists.txt reads it
// from the library), else Debian 12's (package libosmesa6).
#ifndef NSR_OSMESA_SONAME
#define NSR_OSMESA_SONAME "libOSMesa.so.8"
#endif

namespace nsr::render {
namespace {

// Opens libOSMesa and takes every function of the table from it.
OsmesaLibrary load_osmesa_library() {
  const SharedLibrary library(NSR_OSMESA_SONAME, "render");
  OsmesaLibrary functions;
  library.resolve(functions.OSMesaCreateContextAttribs, "OSMesaCreateContextAttribs");
  library.resolve(functions.OSMesaMakeCurrent, "OSMesaMakeCurrent");
  library.resolve(functions.OSMesaDestroyContext, "OSMesaDestroyContext");
  library.resolve(functions.OSMesaGetProcAddress, "OSMesaGetProcAddress");
  return functions;
}

}  // namespace

const OsmesaLibrary& osmesa_library() {
  static const OsmesaLibrary functions = load_osmesa_library();
  return functions;
}

}  // namespace nsr::render
