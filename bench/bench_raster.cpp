// Rasterizer and batch loader throughput on a real dataset (e.g. a SUMO one from `actseq dataset build --sumo`):
// samples/s of one thread at 128, 96 and 64 px (= per core), the raster options of issue #20 (forward crop, lane
// layers) one by one, the cost of reading a sample, and the loader with 1 and 2 workers. The dataset comes from
// --dataset=DIR or ACTSEQ_BENCH_DATASET; without one the benchmark says so and exits 0.
//
//   ACTSEQ_BENCH_DATASET=out/dataset-step6 build/release/bench/bench_raster
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/predictor/batch_loader.hpp"
#include "actseq/predictor/raster.hpp"

namespace {

using actseq::predictor::BatchLoader;
using actseq::predictor::LoaderOptions;
using actseq::predictor::MapCache;
using actseq::predictor::Rasterizer;
using actseq::predictor::RasterSpec;

constexpr std::string_view kSplit = "train";
constexpr std::size_t kSamples = 512;  // spread over the split, so several scenes and maps are drawn

struct Fixture {
  std::optional<actseq::data::DatasetReader> reader;
  std::optional<MapCache> maps;
  std::vector<std::size_t> positions;
  std::vector<actseq::data::Sample> samples;
  std::vector<std::shared_ptr<const actseq::map::LaneGraph>> lanes;  // per sample
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void load(const std::string& dataset) {
  Fixture& f = fixture();
  f.reader.emplace(dataset);
  f.maps.emplace(*f.reader);
  const std::size_t size = f.reader->size(kSplit);
  const std::size_t count = std::min(kSamples, size);
  for (std::size_t k = 0; k < count; ++k) f.positions.push_back(k * size / count);
  for (const std::size_t position : f.positions) {
    f.samples.push_back(f.reader->get(kSplit, position));
    f.lanes.push_back(f.maps->get(f.samples.back().map_key));
  }
}

// One thread drawing samples (a rotation within +-5 degrees each, as in training): samples/s per core.
void BM_Render(benchmark::State& state) {
  const Fixture& f = fixture();
  RasterSpec spec;
  spec.resolution_px = static_cast<int>(state.range(0));
  const bool with_map = state.range(1) != 0;
  const Rasterizer rasterizer(spec);
  std::vector<float> out(spec.floats_per_sample());
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % f.samples.size();
    const double rotation = (static_cast<double>(i % 11) - 5.0) * 0.0174533;
    rasterizer.render(f.samples[i], with_map ? f.lanes[i].get() : nullptr, rotation, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  double agents = 0;
  for (const actseq::data::Sample& s : f.samples) agents += static_cast<double>(s.agents.size());
  state.counters["agents_per_sample"] =
      benchmark::Counter(agents / static_cast<double>(f.samples.size()), benchmark::Counter::kAvgThreads);
}
BENCHMARK(BM_Render)
    ->ArgNames({"px", "map"})
    ->Args({128, 1})
    ->Args({96, 1})
    ->Args({64, 1})
    ->Args({128, 0})
    ->Unit(benchmark::kMicrosecond);
// Two threads drawing at once, each into its own buffer: how the two cores scale without the loader.
BENCHMARK(BM_Render)->ArgNames({"px", "map"})->Args({128, 1})->Args({64, 1})->Threads(2)->UseRealTime();

// The raster options one at a time (0 the paper's spec, 1 forward crop 15 m, 2 direction, 3 turns, 4 lane change,
// 5 traffic lights without states, 6 forward crop + direction + turns + lane change): the cost of each layer.
RasterSpec option_spec(int option, int resolution_px) {
  RasterSpec spec;
  spec.resolution_px = resolution_px;
  if (option == 1 || option == 6) spec.forward_offset_m = 15;
  spec.lane_layers.direction = option == 2 || option == 6;
  spec.lane_layers.turns = option == 3 || option == 6;
  spec.lane_layers.lane_change = option == 4 || option == 6;
  spec.lane_layers.traffic_lights = option == 5;
  return spec;
}
void BM_RenderOption(benchmark::State& state) {
  const Fixture& f = fixture();
  const RasterSpec spec = option_spec(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const Rasterizer rasterizer(spec);
  std::vector<float> out(spec.floats_per_sample());
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % f.samples.size();
    const double rotation = (static_cast<double>(i % 11) - 5.0) * 0.0174533;
    rasterizer.render(f.samples[i], f.lanes[i].get(), rotation, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["channels"] = static_cast<double>(spec.channels_per_frame());
}
BENCHMARK(BM_RenderOption)
    ->ArgNames({"option", "px"})
    ->ArgsProduct({{0, 1, 2, 3, 4, 5, 6}, {64, 128}})
    ->Unit(benchmark::kMicrosecond);

// DatasetReader::get: open the shard, read and check one record, decode it.
void BM_ReadSample(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t k = 0;
  for (auto _ : state) {
    actseq::data::Sample s = f.reader->get(kSplit, f.positions[k++ % f.positions.size()]);
    benchmark::DoNotOptimize(s.agents.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ReadSample)->Unit(benchmark::kMicrosecond);

// The same with the shards kept open (data::ShardStreams, what the loader's workers use).
void BM_ReadSampleOpenShards(benchmark::State& state) {
  const Fixture& f = fixture();
  actseq::data::ShardStreams shards;
  std::size_t k = 0;
  for (auto _ : state) {
    actseq::data::Sample s = f.reader->get(kSplit, f.positions[k++ % f.positions.size()], shards);
    benchmark::DoNotOptimize(s.agents.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ReadSampleOpenShards)->Unit(benchmark::kMicrosecond);

// The decoding part of a read (the rest is opening the shard, reading and hashing the record).
void BM_DecodeSample(benchmark::State& state) {
  const Fixture& f = fixture();
  std::vector<std::string> records;
  for (const actseq::data::Sample& s : f.samples) records.push_back(actseq::data::encode_sample(s));
  std::size_t k = 0;
  for (auto _ : state) {
    actseq::data::Sample s = actseq::data::decode_sample(records[k++ % records.size()], "bench");
    benchmark::DoNotOptimize(s.agents.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodeSample)->Unit(benchmark::kMicrosecond);

// The loader end to end (read + draw + batch, augmentation on), batches of 64, drained as fast as they come; with
// recycle the consumer hands each batch back (its buffers are reused), without it every batch is fresh memory.
void BM_Loader(benchmark::State& state) {
  Fixture& f = fixture();
  RasterSpec spec;
  spec.resolution_px = static_cast<int>(state.range(0));
  LoaderOptions options;
  options.workers = static_cast<std::size_t>(state.range(1));
  options.augment = true;
  const bool recycle = state.range(2) != 0;
  double read_s = 0;
  double render_s = 0;
  std::vector<std::size_t> order;  // 4 x 512 samples = 32 batches: the first, fresh batches weigh little
  for (int pass = 0; pass < 4; ++pass) order.insert(order.end(), f.positions.begin(), f.positions.end());
  for (auto _ : state) {
    BatchLoader loader(*f.reader, std::string(kSplit), spec, order, options, *f.maps);
    while (std::optional<actseq::predictor::Batch> batch = loader.next()) {
      benchmark::DoNotOptimize(batch->inputs.data());
      if (recycle) loader.recycle(std::move(*batch));
    }
    read_s += loader.read_seconds();
    render_s += loader.render_seconds();
  }
  const auto samples = static_cast<double>(state.iterations() * order.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(samples));
  state.counters["read_us_per_sample"] = read_s / samples * 1e6;
  state.counters["render_us_per_sample"] = render_s / samples * 1e6;
}
BENCHMARK(BM_Loader)
    ->ArgNames({"px", "workers", "recycle"})
    ->Args({128, 1, 1})
    ->Args({128, 2, 1})
    ->Args({64, 1, 1})
    ->Args({64, 2, 1})
    ->Args({128, 1, 0})
    ->Args({64, 1, 0})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  std::string dataset;
  if (const char* env = std::getenv("ACTSEQ_BENCH_DATASET")) dataset = env;
  std::vector<char*> args;  // argv without --dataset=, for Google Benchmark's own flags
  for (int i = 0; i < argc; ++i) {
    const std::string_view arg(argv[i]);
    if (arg.starts_with("--dataset="))
      dataset = std::string(arg.substr(10));
    else
      args.push_back(argv[i]);
  }
  if (dataset.empty()) {
    std::cout << "bench_raster: no dataset (pass --dataset=DIR or set ACTSEQ_BENCH_DATASET): skipped\n";
    return 0;
  }
  try {
    load(dataset);
  } catch (const std::exception& e) {
    std::cerr << "bench_raster: " << e.what() << "\n";
    return 1;
  }
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
