// Tests of render/osmesa_library: libOSMesa (and the LLVM it brings) is not loaded when a
// process starts, only by the first OSMesa context; the function table is then complete.

#include "render/osmesa_library.h"

#include <gtest/gtest.h>

#include "render/osmesa_context.h"
#include "tests/render/loaded_libraries.h"

namespace nsr::render {
namespace {

using test_support::shared_library_loaded;

// Whether libOSMesa was loaded before main (the dynamic loader's start-up work), read during the
// static initialisation of this test program, before any test can render.
const bool kOsmesaLoadedAtStartUp = shared_library_loaded("libOSMesa.so");
// Whether LLVM (which libOSMesa needs for llvmpipe) was loaded before main.
const bool kLlvmLoadedAtStartUp = shared_library_loaded("libLLVM");

TEST(OsmesaLibrary, IsNotLoadedAtStartUp) {
  EXPECT_FALSE(kOsmesaLoadedAtStartUp) << "libOSMesa is loaded at start-up: is it linked?";
  EXPECT_FALSE(kLlvmLoadedAtStartUp) << "libLLVM is loaded at start-up: is libOSMesa linked?";
}

TEST(OsmesaLibrary, TheFirstContextLoadsIt) {
  { OsmesaContext context(8, 8); }
  EXPECT_TRUE(shared_library_loaded("libOSMesa.so"));
  EXPECT_TRUE(shared_library_loaded("libLLVM"));
}

TEST(OsmesaLibrary, TheTableIsCompleteAndLoadedOnce) {
  const OsmesaLibrary& osmesa = osmesa_library();
  EXPECT_NE(osmesa.OSMesaCreateContextAttribs, nullptr);
  EXPECT_NE(osmesa.OSMesaMakeCurrent, nullptr);
  EXPECT_NE(osmesa.OSMesaDestroyContext, nullptr);
  EXPECT_NE(osmesa.OSMesaGetProcAddress, nullptr);
  EXPECT_EQ(&osmesa_library(), &osmesa);
  EXPECT_NE(osmesa.OSMesaGetProcAddress("glClear"), nullptr);
}

}  // namespace
}  // namespace nsr::render
