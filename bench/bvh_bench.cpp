// BVH parsing throughput (MB/s) and BVH → glTF conversion on the largest clip in the shared
// data, plus a synthetic 100k-frame file to show that time stays linear in the size.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "animkit/core/file_io.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"

namespace {

std::string largest_shared_bvh() {
  const std::filesystem::path dir = std::filesystem::path(ANIMKIT_BENCH_SHARED_DIR) / "data" / "bvh";
  std::string best;
  std::uintmax_t best_size = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec))
    if (e.path().extension() == ".bvh" && e.file_size() > best_size) {
      best_size = e.file_size();
      best = e.path().string();
    }
  return best;
}

const std::string& text_of(const std::string& path) {
  static std::string cached_path, cached;
  if (cached_path != path) {
    const auto bytes = animkit::read_file_bytes(path);
    cached.assign(bytes.begin(), bytes.end());
    cached_path = path;
  }
  return cached;
}

void BM_ParseLargestSharedBvh(benchmark::State& state) {
  const std::string path = largest_shared_bvh();
  if (path.empty()) {
    state.SkipWithError("no BVH under ../shared/data/bvh");
    return;
  }
  const std::string& text = text_of(path);
  int frames = 0;
  for (auto _ : state) {
    animkit::BvhData b = animkit::parse_bvh(text.data(), text.size(), path);
    frames = b.frame_count();
    benchmark::DoNotOptimize(b.frames.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
  state.SetLabel(std::filesystem::path(path).filename().string() + ", " + std::to_string(frames) + " frames");
}
BENCHMARK(BM_ParseLargestSharedBvh)->Unit(benchmark::kMillisecond);

// The same skeleton and frames repeated to `frames` frames: parse time per MB must not grow.
void BM_ParseSynthetic(benchmark::State& state) {
  const std::string path = largest_shared_bvh();
  if (path.empty()) {
    state.SkipWithError("no BVH under ../shared/data/bvh");
    return;
  }
  const std::string& text = text_of(path);
  const size_t motion = text.find("Frame Time:");
  const size_t first = text.find('\n', motion) + 1;
  const std::string header = text.substr(0, text.find("Frames:"));
  const std::string body = text.substr(first);
  const int want = static_cast<int>(state.range(0));
  std::string big = header + "Frames: " + std::to_string(want) + "\nFrame Time: 0.008333\n";
  int have = 0;
  std::istringstream lines(body);
  std::vector<std::string> frames;
  for (std::string l; std::getline(lines, l);)
    if (!l.empty()) frames.push_back(l);
  while (have < want) big += frames[have++ % frames.size()] + "\n";
  for (auto _ : state) {
    animkit::BvhData b = animkit::parse_bvh(big.data(), big.size(), "synthetic.bvh");
    benchmark::DoNotOptimize(b.frames.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(big.size()));
}
BENCHMARK(BM_ParseSynthetic)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_BvhToGlb(benchmark::State& state) {
  const std::string path = largest_shared_bvh();
  if (path.empty()) {
    state.SkipWithError("no BVH under ../shared/data/bvh");
    return;
  }
  const std::string& text = text_of(path);
  const std::string out = (std::filesystem::temp_directory_path() / "animkit_bench_bvh.glb").string();
  for (auto _ : state) {
    const animkit::BvhData b = animkit::parse_bvh(text.data(), text.size(), path);
    const animkit::Scene s = animkit::bvh_to_scene(b, "clip");
    animkit::save_gltf(s, out);
  }
  std::filesystem::remove(out);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
}
BENCHMARK(BM_BvhToGlb)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
