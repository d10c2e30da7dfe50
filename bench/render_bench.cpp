// Speed of headless rendering (render/): frames per second of the full FetchPickAndPlace scene
// at 640x480 through OSMesa (llvmpipe on the CPU) with this renderer's shadows, read-back and
// anti-aliasing (render/antialiasing, on the CPU) into an RGB8 image; and the seconds to encode
// one 50-step episode (51 frames) to H.264 MP4. MuJoCo's own renderer draws this scene through
// OSMesa at 59.5 fps with 4x MSAA and 125.7 fps without (MuJoCo 2.2.2, llvmpipe, render and
// read-back, measured on a 2-vCPU Intel Xeon, AVX-512, Debian 12):
// x_mujoco_aa compares with the first, x_mujoco_no_aa with the second.
//
//   ./build/bench/render_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "render/antialiasing.h"
#include "render/camera.h"
#include "render/scene_renderer.h"
#include "render/video_encoder.h"
#include "sim/fetch_env.h"

namespace {

using namespace nsr;

// One frame of the scene after reset, rendered and read back.
void BM_RenderFrame(benchmark::State& state) {
  const int width = int(state.range(0)), height = int(state.range(1));
  std::unique_ptr<sim::FetchEnv> env = sim::make_fetch_env("FetchPickAndPlace");
  env->reset(std::uint64_t{1});
  const sim::SceneSnapshot snapshot = env->scene_snapshot();
  const render::Camera camera = render::Camera::named("default");
  render::SceneRenderer renderer;
  renderer.render(snapshot, camera, width, height);  // meshes uploaded once
  long frames = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(renderer.render(snapshot, camera, width, height));
    ++frames;
  }
  state.counters["fps"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
  state.counters["x_mujoco_aa"] =
      benchmark::Counter(double(frames) / 59.5, benchmark::Counter::kIsRate);
  state.counters["x_mujoco_no_aa"] =
      benchmark::Counter(double(frames) / 125.7, benchmark::Counter::kIsRate);
}

// Encoding one episode's 51 frames (already rendered) to an MP4: the time per iteration is the
// seconds per episode.
void BM_EncodeEpisode(benchmark::State& state) {
  std::unique_ptr<sim::FetchEnv> env = sim::make_fetch_env("FetchPickAndPlace");
  env->reset(std::uint64_t{1});
  render::SceneRenderer renderer;
  const render::Camera camera = render::Camera::named("default");
  std::vector<render::Image> frames;
  Eigen::VectorXd action = Eigen::VectorXd::Zero(4);
  for (int t = 0; t <= 50; ++t) {
    frames.push_back(renderer.render(env->scene_snapshot(), camera, 640, 480));
    action[0] = 0.5;
    env->step(action);
  }
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("nsr_render_bench_" + std::to_string(getpid()) + ".mp4"))
                               .string();
  for (auto _ : state) {
    render::VideoEncoder encoder(path, 640, 480, 25);
    for (const render::Image& frame : frames) encoder.add_frame(frame);
    encoder.finish();
  }
  std::filesystem::remove(path);
}

// The anti-aliasing pass alone (render/antialiasing, part of every BM_RenderFrame frame) on a
// rendered 640x480 frame, laid out as GL reads it back.
void BM_AntialiasFrame(benchmark::State& state) {
  std::unique_ptr<sim::FetchEnv> env = sim::make_fetch_env("FetchPickAndPlace");
  env->reset(std::uint64_t{1});
  render::SceneRenderer renderer;
  const render::Image frame =
      renderer.render(env->scene_snapshot(), render::Camera::named("default"), 640, 480);
  std::vector<std::uint8_t> rgba(std::size_t{640} * 480 * 4, 255);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x)
      for (int c = 0; c < 3; ++c)
        rgba[(std::size_t(479 - y) * 640 + x) * 4 + c] = frame.pixel(x, y)[c];
  render::Antialiasing antialiasing;
  render::Image out;
  for (auto _ : state) {
    antialiasing.apply(rgba.data(), 640, 480, out);
    benchmark::DoNotOptimize(out.rgb.data());
  }
}

}  // namespace

BENCHMARK(BM_RenderFrame)
    ->Args({640, 480})
    ->Args({500, 500})
    ->Args({84, 84})
    ->ArgNames({"width", "height"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AntialiasFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncodeEpisode)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
