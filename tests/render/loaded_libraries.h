#pragma once
// Which shared libraries this process has loaded (dl_iterate_phdr), for the tests that show
// render/ loads OSMesa and FFmpeg on first use only.

#include <link.h>

#include <string>
#include <string_view>

namespace nsr::test_support {

// Whether a loaded shared object's file name (without its folder) starts with `prefix`, e.g.
// "libOSMesa.so" or "libavcodec.so".
inline bool shared_library_loaded(const std::string& prefix) {
  // What the walk over the loaded objects looks for and finds.
  struct Search {
    std::string_view prefix;  // the file name's start looked for
    bool found = false;       // whether a loaded object's file name has it
  };
  Search search{prefix};
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) {
        auto& search = *static_cast<Search*>(data);
        const std::string_view path = info->dlpi_name != nullptr ? info->dlpi_name : "";
        const std::size_t slash = path.rfind('/');
        const std::string_view file =
            slash == std::string_view::npos ? path : path.substr(slash + 1);
        search.found = file.starts_with(search.prefix);
        return search.found ? 1 : 0;  // non-zero stops the walk
      },
      &search);
  return search.found;
}

}  // namespace nsr::test_support
