// Shared libraries opened at run time (see shared_library.h).

#include "render/shared_library.h"

#include <dlfcn.h>

#include <stdexcept>
#include <utility>

namespace nsr::render {
namespace {

// dlerror()'s text of the last failure, or a fallback when it has none.
std::string last_dl_error() {
  const char* text = dlerror();
  return text != nullptr ? text : "unknown dynamic loader error";
}

}  // namespace

SharedLibrary::SharedLibrary(std::string soname, std::string purpose)
    : soname_(std::move(soname)), purpose_(std::move(purpose)) {
  handle_ = dlopen(soname_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle_ == nullptr) {
    throw std::runtime_error("cannot load " + soname_ + " (needed to " + purpose_ +
                             "): " + last_dl_error());
  }
}

void* SharedLibrary::symbol(const char* name) const {
  dlerror();  // clear an earlier error, so that a failure below reports its own
  void* address = dlsym(handle_, name);
  if (address == nullptr) {
    throw std::runtime_error("cannot find " + std::string(name) + " in " + soname_ +
                             " (needed to " + purpose_ + "): " + last_dl_error());
  }
  return address;
}

}  // namespace nsr::render
