// Map benchmarks: load time of a SUMO 10x10 grid and of a >= 20,000-segment AV2-style city; lanes-within-5 m rate.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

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
      const std::string cmd = "SUMO_HOME=/usr/share/sumo netgenerate --grid --grid.number 10 --grid.length 150 "
                              "--default.lanenumber 3 --turn-lanes 1 --turn-lanes.length 40 --tls.guess true "
                              "--seed 1 -o " + p.string() + " > /dev/null 2>&1";
      if (std::system(cmd.c_str()) != 0) throw std::runtime_error("netgenerate failed: " + cmd);
    }
    return p;
  }();
  return path;
}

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

// Query points where vehicles are: on or near lanes (random lane, random arc length, up to 3 m off).
void BM_LanesWithin5m(benchmark::State& state) {
  static const LaneGraph graph = actseq::map::read_argoverse2_json(av2_city());
  std::mt19937 rng(42 + state.thread_index());
  std::vector<actseq::geometry::Point> points;
  std::uniform_int_distribution<std::size_t> pick(0, graph.size() - 1);
  std::uniform_real_distribution<double> unit(0, 1), off(-3, 3);
  for (int i = 0; i < 65536; ++i) {
    const auto& lane = graph.lanes()[pick(rng)];
    const double s = unit(rng) * lane.length_m();
    const auto p = actseq::geometry::point_at(lane.centerline, lane.arc_length_m, s);
    const double h = actseq::geometry::heading_at(lane.centerline, lane.arc_length_m, s);
    points.push_back(p + off(rng) * actseq::geometry::Point(-std::sin(h), std::cos(h)));
  }
  std::vector<actseq::map::LaneIndex> found;
  std::size_t i = 0, total = 0;
  for (auto _ : state) {
    graph.lanes_within(points[i++ & 65535], 5.0, found);
    total += found.size();
    benchmark::DoNotOptimize(found.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["lanes_per_query"] = static_cast<double>(total) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_LanesWithin5m)->Threads(1)->Threads(2)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
