// Speed of headless rendering (render/): frames per second of the full FetchPickAndPlace scene
// at 640x480 through OSMesa (llvmpipe on the CPU) with this renderer's 4x MSAA, shadows and the
// read-back into an RGB8 image; and the seconds to encode one 50-step episode (51 frames) to
// H.264 MP4. MuJoCo's own renderer draws this scene through OSMesa at 59.5 fps with 4x MSAA and
// 125.7 fps without (reference-numbers.md section 10.2).
//
//   ./build/bench/render_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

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
  state.counters["x_mujoco_msaa"] =
      benchmark::Counter(double(frames) / 59.5, benchmark::Counter::kIsRate);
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

}  // namespace

BENCHMARK(BM_RenderFrame)
    ->Args({640, 480})
    ->Args({500, 500})
    ->Args({84, 84})
    ->ArgNames({"width", "height"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncodeEpisode)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
