// Whole-scene inference (results/bench_predictor.md): the 50 vehicles of one moment of a SUMO recording, rasters
// drawn and the network run on them as one batch, timed end to end (median and p95 of repeated runs).
//
//   bench_predictor_scene --data DATASET --model MODEL_DIR [--split test] [--threads 2] [--repeats 30]
//
// The scene: the (scene, t0) of the split with the most samples; when it has fewer than 50, the samples nearest
// in time of the same scene fill it up (a dataset keeps a share of each moment's vehicles, the mined ones).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "actseq/core/process_tuning.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/predictor/raster.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kSceneVehicles = 50;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double percentile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  actseq::tune_process_for_batches();  // as every actseq binary does at start-up
  std::string dataset_path;
  std::string model_path;
  std::string split = "test";
  int threads = 2;
  int repeats = 30;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--data") dataset_path = argv[i + 1];
    if (flag == "--model") model_path = argv[i + 1];
    if (flag == "--split") split = argv[i + 1];
    if (flag == "--threads") threads = std::atoi(argv[i + 1]);
    if (flag == "--repeats") repeats = std::atoi(argv[i + 1]);
  }
  if (dataset_path.empty() || model_path.empty()) {
    std::cerr << "usage: bench_predictor_scene --data DATASET --model MODEL_DIR [--split test] [--threads 2] "
                 "[--repeats 30]\n";
    return 2;
  }
  try {
    const actseq::data::DatasetReader dataset(dataset_path);
    // The busiest moment of the split, then the same scene's samples nearest in time.
    std::map<std::pair<std::string, long>, std::vector<std::size_t>> moments;
    std::vector<std::pair<std::string, double>> keys;
    dataset.for_each(split, [&](const actseq::data::Sample& s) {
      moments[{s.scene, std::lround(s.t0_s * 10)}].push_back(keys.size());
      keys.emplace_back(s.scene, s.t0_s);
    });
    auto busiest = std::max_element(moments.begin(), moments.end(),
                                    [](const auto& a, const auto& b) { return a.second.size() < b.second.size(); });
    const std::string scene = busiest->first.first;
    const double t0 = static_cast<double>(busiest->first.second) / 10;
    std::vector<std::size_t> chosen(busiest->second.begin(), busiest->second.end());
    std::vector<std::pair<double, std::size_t>> nearby;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (keys[i].first == scene && std::find(chosen.begin(), chosen.end(), i) == chosen.end()) {
        nearby.emplace_back(std::abs(keys[i].second - t0), i);
      }
    }
    std::sort(nearby.begin(), nearby.end());
    for (std::size_t k = 0; chosen.size() < kSceneVehicles && k < nearby.size(); ++k)
      chosen.push_back(nearby[k].second);
    std::vector<actseq::data::Sample> samples;
    for (std::size_t i : chosen) samples.push_back(dataset.get(split, i));

    actseq::predictor::Network network = actseq::predictor::Network::load(model_path, static_cast<unsigned>(threads));
    const actseq::predictor::RasterSpec& spec = network.raster_spec();  // the own network's or a TorchScript model's
    const actseq::predictor::Rasterizer rasterizer(spec);
    actseq::predictor::MapCache maps(dataset);
    const auto lanes = maps.get(samples.front().map_key);  // one scene, one map (read once, outside the timing)
    const std::size_t floats = spec.floats_per_sample();
    std::vector<float> inputs(samples.size() * floats);
    const std::int64_t r = spec.resolution_px;

    std::vector<double> render_ms;
    std::vector<double> forward_ms;
    std::vector<double> total_ms;
    for (int rep = 0; rep < repeats + 2; ++rep) {  // two warm-up runs
      const auto start = Clock::now();
      // Rasters on `threads` threads (the network's threads are idle meanwhile), then one batch forward.
      std::vector<std::thread> workers;
      for (int t = 0; t < threads; ++t) {
        workers.emplace_back([&, t] {
          for (std::size_t i = static_cast<std::size_t>(t); i < samples.size();
               i += static_cast<std::size_t>(threads)) {
            rasterizer.render(samples[i], lanes.get(), 0.0, std::span<float>(inputs.data() + i * floats, floats));
          }
        });
      }
      for (std::thread& w : workers) w.join();
      const double rendered = ms_since(start);
      network.predict(inputs, samples.size());  // forward + softmax (and the copy out)
      const double total = ms_since(start);
      if (rep < 2) continue;
      render_ms.push_back(rendered);
      forward_ms.push_back(total - rendered);
      total_ms.push_back(total);
    }
    std::cout << fmt::format(
        "scene {} around t0 = {:.1f} s: {} vehicles ({} at that moment), model {} ({} px), {} threads, {} runs\n",
        scene, t0, samples.size(), busiest->second.size(), network.config() ? network.config()->name : network.name(),
        r, threads, repeats);
    std::cout << "| part | median ms | p95 ms |\n|:--|--:|--:|\n";
    std::cout << fmt::format("| rasters ({} vehicles) | {:.1f} | {:.1f} |\n", samples.size(),
                             percentile(render_ms, 0.5), percentile(render_ms, 0.95));
    std::cout << fmt::format("| network forward + softmax | {:.1f} | {:.1f} |\n", percentile(forward_ms, 0.5),
                             percentile(forward_ms, 0.95));
    std::cout << fmt::format("| **whole scene** | **{:.1f}** | **{:.1f}** |\n", percentile(total_ms, 0.5),
                             percentile(total_ms, 0.95));
  } catch (const std::exception& e) {
    std::cerr << "bench_predictor_scene: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
