// Camera lists of video recordings and their files (see video_cameras.h).

#include "experiments/video_cameras.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "sim/printable_text.h"

namespace nsr::experiments {
namespace {

// `text` without blanks at either end.
std::string_view trimmed(std::string_view text) {
  const auto blank = [](char c) { return c == ' ' || c == '\t'; };
  while (!text.empty() && blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && blank(text.back())) text.remove_suffix(1);
  return text;
}

}  // namespace

std::vector<std::string> parse_camera_list(std::string_view text) {
  if (trimmed(text).empty()) throw std::invalid_argument("names no camera");
  std::vector<std::string> names;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    names.emplace_back(
        trimmed(text.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (names.back().empty())
      throw std::invalid_argument("empty camera name in '" + sim::printable_text(text) + "'");
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  cameras_named(names);  // unknown and repeated names
  return names;
}

std::vector<render::Camera> cameras_named(const std::vector<std::string>& names) {
  if (names.empty()) throw std::invalid_argument("names no camera");
  std::vector<render::Camera> cameras;
  for (auto name = names.begin(); name != names.end(); ++name) {
    try {
      cameras.push_back(render::Camera::named(*name));
    } catch (const std::invalid_argument& unknown) {
      throw std::invalid_argument(sim::printable_text(unknown.what()));  // it quotes the name
    }
    if (std::find(names.begin(), name, *name) != name)
      throw std::invalid_argument("camera '" + sim::printable_text(*name) + "' listed twice");
  }
  return cameras;
}

std::vector<std::string> camera_video_paths(const std::string& path,
                                            const std::vector<std::string>& cameras) {
  std::vector<std::string> paths;
  const std::filesystem::path file(path);
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (i == 0) {
      paths.push_back(path);
      continue;
    }
    std::filesystem::path other = file;
    other.replace_filename(file.stem().string() + "-" + cameras[i] + file.extension().string());
    paths.push_back(other.string());
  }
  return paths;
}

std::string camera_video_list(const std::string& path, const std::vector<std::string>& cameras) {
  std::string list;
  for (const std::string& file : camera_video_paths(path, cameras))
    list += (list.empty() ? "" : ", ") + file;
  return list;
}

}  // namespace nsr::experiments
