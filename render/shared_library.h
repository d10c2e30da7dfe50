#pragma once
// Shared libraries opened at run time (dlopen) and the functions taken from them (dlsym): how
// render/ reaches OSMesa and FFmpeg, which pull in more than a hundred libraries (LLVM, codecs)
// that a process which never renders or encodes a video should not load at start-up.

#include <string>

namespace nsr::render {

// One shared library opened with dlopen. It stays loaded for the rest of the process (never
// dlclose'd): the function pointers taken from it live in process-wide tables. Copies share the
// same library.
class SharedLibrary {
 public:
  // Opens `soname` (e.g. "libOSMesa.so.8") with RTLD_NOW | RTLD_LOCAL; `purpose` says what it is
  // needed for ("render"). Throws std::runtime_error with one line on failure:
  // "cannot load <soname> (needed to <purpose>): <dlerror()>".
  SharedLibrary(std::string soname, std::string purpose);

  // The address of the symbol `name`. Throws std::runtime_error with one line when the library
  // has none: "cannot find <name> in <soname> (needed to <purpose>): <dlerror()>".
  void* symbol(const char* name) const;

  // Sets `function` to the library's function `name` (symbol(), cast to the pointer's type).
  template <typename FunctionPointer>
  void resolve(FunctionPointer& function, const char* name) const {
    function = reinterpret_cast<FunctionPointer>(symbol(name));
  }

  // The name the library was opened by.
  const std::string& soname() const { return soname_; }

 private:
  void* handle_ = nullptr;  // dlopen's handle, never null after construction
  std::string soname_;      // the name given to dlopen
  std::string purpose_;     // what the library is needed for, for error messages
};

}  // namespace nsr::render
