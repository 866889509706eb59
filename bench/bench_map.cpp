// Map benchmarks: load time of SUMO grids (and, for 10x10 / 30x30 / 60x60, the peak memory of a fresh process that
// loads one) and of a >= 20,000-segment AV2-style city; lanes-within-5 m rate for a few spatial index layouts and two
// query patterns.
#include <benchmark/benchmark.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/map/readers.hpp"
#include "synthetic_av2_map.hpp"

namespace {

namespace fs = std::filesystem;
using actseq::map::LaneGraph;

fs::path bench_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / "actseq_bench_map";
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// 10x10 grid, 3 lanes, dedicated turn lanes, generated once by netgenerate.
const fs::path& sumo_grid() {
  static const fs::path path = [] {
    const fs::path p = bench_dir() / "grid10.net.xml";
    if (!fs::exists(p)) {
      const std::string cmd =
          "SUMO_HOME=/usr/share/sumo netgenerate --grid --grid.number 10 --grid.length 150 "
          "--default.lanenumber 3 --turn-lanes 1 --turn-lanes.length 40 --tls.guess true "
          "--seed 1 -o " +
          p.string() + " > /dev/null 2>&1";
      if (std::system(cmd.c_str()) != 0) throw std::runtime_error("netgenerate failed: " + cmd);
    }
    return p;
  }();
  return path;
}

// The grids of issue 13 (a 60x60 one is 35.7 MB with 90,976 lanes): 2 lanes per direction, no turnarounds.
const fs::path& sumo_square_grid(std::int64_t n) {
  static std::mutex mutex;
  static std::map<std::int64_t, fs::path> paths;
  const std::lock_guard lock(mutex);
  auto& path = paths[n];
  if (path.empty()) {
    const fs::path p = bench_dir() / ("grid" + std::to_string(n) + "x" + std::to_string(n) + ".net.xml");
    if (!fs::exists(p)) {
      const std::string cmd = "SUMO_HOME=/usr/share/sumo netgenerate --grid --grid.number " + std::to_string(n) +
                              " --default.lanenumber 2 --no-turnarounds --seed 1 -o " + p.string() +
                              " > /dev/null 2>&1";
      if (std::system(cmd.c_str()) != 0) throw std::runtime_error("netgenerate failed: " + cmd);
    }
    path = p;
  }
  return path;
}

// Peak resident memory (MiB) of a fresh process of this benchmark that loads `map` once (see main): the benchmark
// process itself holds other maps, so its own high-water mark would say nothing.
double peak_rss_of_one_load_mib(const fs::path& map) {
  std::string self = fs::read_symlink("/proc/self/exe").string();
  std::string flag = "--load-map-once", path = map.string();
  char* argv[] = {self.data(), flag.data(), path.data(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, self.c_str(), nullptr, nullptr, argv, environ) != 0) return -1;
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  return static_cast<double>(usage.ru_maxrss) / 1024;  // Linux reports kilobytes
}

// Arg: grid size n (n x n junctions). Counters: lanes, time per lane (linear cost means it stays flat as n grows),
// peak memory of one load in its own process.
void BM_LoadSumoSquareGrid(benchmark::State& state) {
  const fs::path& path = sumo_square_grid(state.range(0));
  std::size_t lanes = 0;
  for (auto _ : state) {
    const LaneGraph graph = actseq::map::read_sumo_net(path);
    lanes = graph.size();
    benchmark::DoNotOptimize(lanes);
  }
  state.counters["lanes"] = static_cast<double>(lanes);
  state.counters["time_per_lane"] = benchmark::Counter(
      static_cast<double>(lanes), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["file_MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
  state.counters["peak_rss_MiB"] = peak_rss_of_one_load_mib(path);
}
BENCHMARK(BM_LoadSumoSquareGrid)->ArgName("n")->Arg(10)->Arg(30)->Arg(60)->Unit(benchmark::kMillisecond);

const fs::path& av2_city() {
  static const fs::path path = [] {
    const fs::path p = bench_dir() / "log_map_archive_synthetic_city.json";
    if (!fs::exists(p)) actseq::write_file_atomically(p, actseq::bench::synthetic_av2_city({}));
    return p;
  }();
  return path;
}

void BM_LoadSumoGrid10x10(benchmark::State& state) {
  std::size_t lanes = 0;
  for (auto _ : state) {
    const LaneGraph graph = actseq::map::read_sumo_net(sumo_grid());
    lanes = graph.size();
    benchmark::DoNotOptimize(lanes);
  }
  state.counters["lanes"] = static_cast<double>(lanes);
}
BENCHMARK(BM_LoadSumoGrid10x10)->Unit(benchmark::kMillisecond);

void BM_LoadAv2City(benchmark::State& state) {
  std::size_t lanes = 0;
  for (auto _ : state) {
    const LaneGraph graph = actseq::map::read_argoverse2_json(av2_city());
    lanes = graph.size();
    benchmark::DoNotOptimize(lanes);
  }
  state.counters["lanes"] = static_cast<double>(lanes);
}
BENCHMARK(BM_LoadAv2City)->Unit(benchmark::kMillisecond);

// The AV2 city with a given spatial index layout (cell and pad in decimetres), parsed once per layout.
const LaneGraph& city_graph(std::int64_t cell_dm, std::int64_t pad_dm) {
  static std::mutex mutex;
  static std::map<std::pair<std::int64_t, std::int64_t>, std::unique_ptr<LaneGraph>> graphs;
  const std::lock_guard lock(mutex);
  auto& graph = graphs[{cell_dm, pad_dm}];
  if (!graph) {
    actseq::map::MapReadOptions options;
    options.build.index_cell_m = static_cast<double>(cell_dm) / 10;
    options.build.index_pad_m = static_cast<double>(pad_dm) / 10;
    graph = std::make_unique<LaneGraph>(actseq::map::read_argoverse2_json(av2_city(), options));
  }
  return *graph;
}

// Query points where vehicles are: on or near lanes (random lane, random arc length, up to 3 m off).
// random: every query somewhere else in the city (cache-cold, the worst case);
// along tracks: 50-point walks of 1 m steps along a lane, the labeler's pattern (a 10 Hz track at 10 m/s).
std::vector<actseq::geometry::Point> query_points(const LaneGraph& graph, int seed, bool along_tracks) {
  std::mt19937 rng(seed);
  std::vector<actseq::geometry::Point> points;
  std::uniform_int_distribution<std::size_t> pick(0, graph.size() - 1);
  std::uniform_real_distribution<double> unit(0, 1), off(-3, 3);
  while (points.size() < 65536) {
    const auto& lane = graph.lanes()[pick(rng)];
    const double offset = off(rng);
    double s = unit(rng) * lane.length_m();
    for (int k = 0; k < (along_tracks ? 50 : 1); ++k, s += 1.0) {
      const auto p = actseq::geometry::point_at(lane.centerline, lane.arc_length_m, s);
      const double h = actseq::geometry::heading_at(lane.centerline, lane.arc_length_m, s);
      points.push_back(p + (along_tracks ? offset : off(rng)) * actseq::geometry::Point(-std::sin(h), std::cos(h)));
    }
  }
  points.resize(65536);
  return points;
}

// Args: index cell (dm), index pad (dm; 0 = unpadded, a 5 m query reads a 3x3 block), 1 = queries along tracks.
void BM_LanesWithin5m(benchmark::State& state) {
  const LaneGraph& graph = city_graph(state.range(0), state.range(1));
  const auto points = query_points(graph, 42 + state.thread_index(), state.range(2) == 1);
  std::vector<actseq::map::LaneIndex> found;
  std::size_t i = 0, total = 0;
  for (auto _ : state) {
    graph.lanes_within(points[i++ & 65535], 5.0, found);
    total += found.size();
    benchmark::DoNotOptimize(found.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["lanes_per_query"] = benchmark::Counter(
      static_cast<double>(total) / static_cast<double>(state.iterations()), benchmark::Counter::kAvgThreads);
}
BENCHMARK(BM_LanesWithin5m)
    ->ArgNames({"cell_dm", "pad_dm", "tracks"})
    ->Args({50, 70, 0})  // the default layout
    ->Args({50, 70, 1})
    ->Args({50, 0, 0})  // unpadded, as before the padded layout
    ->Args({30, 70, 0})
    ->Args({50, 50, 0})
    ->Threads(1)
    ->Threads(2)
    ->UseRealTime();

}  // namespace

// `bench_map --load-map-once MAP` loads MAP and exits (the child behind the peak_rss_MiB counter).
int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--load-map-once") == 0) {
    try {
      return actseq::map::read_map(argv[2]).graph.empty() ? 1 : 0;
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return 1;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
