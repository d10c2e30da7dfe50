// Camera lists of video recordings and their files (see video_cameras.h).

#include "experiments/video_cameras.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "render/camera.h"

namespace nsr::experiments {
namespace {

// `text` without blanks at either end.
std::string_view trimmed(std::string_view text) {
  const auto blank = [](char c) { return c == ' ' || c == '\t'; };
  while (!text.empty() && blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && blank(text.back())) text.remove_suffix(1);
  return text;
}

// "a, b, c".
std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

}  // namespace

std::vector<std::string> parse_camera_list(std::string_view text) {
  if (trimmed(text).empty()) throw std::invalid_argument("names no camera");
  const std::vector<std::string> known = render::Camera::names();
  std::vector<std::string> cameras;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string name(
        trimmed(text.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (name.empty())
      throw std::invalid_argument("empty camera name in '" + std::string(text) + "'");
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw std::invalid_argument("unknown camera '" + name + "' (known: " + joined(known) + ")");
    if (std::find(cameras.begin(), cameras.end(), name) != cameras.end())
      throw std::invalid_argument("camera '" + name + "' listed twice");
    cameras.push_back(name);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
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

}  // namespace nsr::experiments
