#pragma once
// The cameras of a video recording as the user names them (`nsr render --camera default,top`,
// the config key `video_camera`), and the file each camera's video goes to.

#include <string>
#include <string_view>
#include <vector>

#include "render/camera.h"

namespace nsr::experiments {

// The cameras of a comma-separated list such as "default,top": each a render::Camera::named
// name, at least one, none twice, in the order given (blanks around a name are ignored). Throws
// std::invalid_argument with a one-line message: "unknown camera 'moon' (known: default, front,
// side, top)", "camera 'top' listed twice", "empty camera name in 'default,'", "names no
// camera".
std::vector<std::string> parse_camera_list(std::string_view text);

// The render::Camera::named camera of each name, in order. Throws std::invalid_argument as
// parse_camera_list does when there is none, one is unknown or one is listed twice.
std::vector<render::Camera> cameras_named(const std::vector<std::string>& names);

// The video file of each camera: `path` itself for the first, and for every other camera
// `<stem>-<camera><extension>` in the same folder ("out/F.mp4" -> "out/F-top.mp4").
std::vector<std::string> camera_video_paths(const std::string& path,
                                            const std::vector<std::string>& cameras);

// camera_video_paths(path, cameras) joined by ", " ("out/F.mp4, out/F-top.mp4"), for messages.
std::string camera_video_list(const std::string& path, const std::vector<std::string>& cameras);

}  // namespace nsr::experiments
