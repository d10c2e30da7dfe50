// The data folder's lookup (see data_directory.h).

#include "sim/data_directory.h"

#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <system_error>

#ifndef NSR_DATA_DIR
#error "NSR_DATA_DIR must be defined by the build"
#endif

namespace nsr::sim {

namespace {

namespace fs = std::filesystem;

// How many folders above the code's file step 2 looks for share/nsr-bullet (bin/nsr: 1,
// lib/python3/dist-packages/nsr_bullet/_core.so: 4).
constexpr int kInstalledLevels = 5;

// Whether `folder` holds the robot.
bool holds_data(const fs::path& folder) {
  std::error_code error;
  return fs::is_regular_file(folder / "robots" / "fetch.urdf", error);
}

// The file (program or shared object) that holds this code, "" when the loader cannot say.
fs::path code_file() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&data_directory), &info) == 0 || !info.dli_fname ||
      !*info.dli_fname)
    return {};
  std::error_code error;
  // A program's own entry may be a bare name: /proc/self/exe is then the file.
  fs::path file = fs::canonical(info.dli_fname, error);
  if (error) file = fs::canonical("/proc/self/exe", error);
  return error ? fs::path() : file;
}

}  // namespace

fs::path data_directory() {
  // 1. The environment.
  if (const char* variable = std::getenv(kDataDirectoryVariable); variable && *variable) {
    const fs::path folder = variable;
    if (!holds_data(folder))
      throw std::runtime_error(std::string(kDataDirectoryVariable) + "=" + folder.string() +
                               ": no robots/fetch.urdf there (it must name nsr-bullet's data "
                               "folder, e.g. <prefix>/share/nsr-bullet)");
    return folder;
  }
  // 2. An installed share/nsr-bullet above the code.
  const fs::path code = code_file();
  fs::path above = code.parent_path();
  for (int level = 0; level < kInstalledLevels && !above.empty(); ++level) {
    const fs::path installed = above.parent_path() / "share" / "nsr-bullet";
    if (holds_data(installed)) return installed;
    if (above == above.parent_path()) break;
    above = above.parent_path();
  }
  // 3. The source tree of the build.
  const fs::path source = NSR_DATA_DIR;
  if (holds_data(source)) return source;
  throw std::runtime_error(
      "cannot find nsr-bullet's data (robots/fetch.urdf): not in $" +
      std::string(kDataDirectoryVariable) + " (unset), not in a share/nsr-bullet above " +
      (code.empty() ? std::string("the program") : code.string()) + ", not in the source tree " +
      source.string() + "; set " + kDataDirectoryVariable +
      " to the data folder (installed: <prefix>/share/nsr-bullet)");
}

}  // namespace nsr::sim
