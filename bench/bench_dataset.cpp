// Throughput of the Argoverse-layout dataset build end to end (read CSV, label the focal agent, smooth the inputs,
// write shards, finalize), at 1 and 2 threads, with a per-stage breakdown on the first files (one thread).
//
//   bench_dataset ROOT MAPDIR [--threads 1,2] [--breakdown 2000]
//
// ROOT is an Argoverse 1 forecasting folder (e.g. from `actseq sim export-argoverse`). Prints Markdown. Wall
// rates depend on what else runs on the machine: the load average and this process's CPU time are printed too.
#include <fmt/format.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/pipeline/dataset_build_argoverse.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double cpu_seconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

std::string load_average() {
  double load[3] = {0, 0, 0};
  if (::getloadavg(load, 3) != 3) return "unknown";
  return fmt::format("{:.2f} {:.2f} {:.2f}", load[0], load[1], load[2]);
}

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Per-stage time on the first `count` train files, one thread, maps already loaded.
void breakdown(const fs::path& root, const fs::path& maps_dir, std::size_t count) {
  std::vector<fs::path> files = actseq::pipeline::list_argoverse_files(root / "train" / "data");
  if (files.size() > count) files.resize(count);
  std::map<std::string, actseq::map::LaneGraph> graphs;
  std::map<std::string, std::string> keys;
  for (const auto& entry : fs::directory_iterator(maps_dir)) {
    const std::string city = actseq::map::argoverse_city_from_filename(entry.path());
    if (city.empty()) continue;
    graphs.emplace(city, actseq::map::read_argoverse1_xml(entry.path()));
    keys.emplace(city, entry.path().filename().string());
  }
  const actseq::pipeline::SampleParams params;
  double read_s = 0, label_s = 0, assemble_s = 0, encode_s = 0;
  std::size_t samples = 0, bytes = 0;
  for (const fs::path& file : files) {
    auto t = Clock::now();
    const actseq::data::Scene scene = actseq::data::read_argoverse_csv(file);
    read_s += since(t);
    const auto focal = scene.focal();
    if (!focal) continue;
    const actseq::pipeline::WindowSampler sampler(graphs.at(scene.city), scene, file.filename().string(),
                                                  keys.at(scene.city), params);
    for (const double t0 : sampler.candidates(focal->value())) {
      t = Clock::now();
      const actseq::pipeline::LabeledWindow window = sampler.label(focal->value(), t0);
      label_s += since(t);
      if (window.excluded) continue;
      t = Clock::now();
      const actseq::data::Sample sample = sampler.assemble(window, std::nullopt);
      assemble_s += since(t);
      t = Clock::now();
      bytes += actseq::data::encode_sample(sample).size();
      encode_s += since(t);
      ++samples;
    }
  }
  const double n = static_cast<double>(files.size());
  fmt::print("\n### Per file, one thread (first {} train files, {} samples, {:.1f} KB per sample)\n\n", files.size(),
             samples, samples ? static_cast<double>(bytes) / 1024.0 / static_cast<double>(samples) : 0.0);
  fmt::print("| stage | ms per file |\n|---|---|\n");
  fmt::print("| read CSV | {:.3f} |\n| label focal window (smooth, HMM, actions) | {:.3f} |\n", 1e3 * read_s / n,
             1e3 * label_s / n);
  fmt::print("| assemble sample (smooth observed part of every agent within 50 m) | {:.3f} |\n", 1e3 * assemble_s / n);
  fmt::print("| encode record | {:.3f} |\n", 1e3 * encode_s / n);
  fmt::print("| sum | {:.3f} |\n", 1e3 * (read_s + label_s + assemble_s + encode_s) / n);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_dataset ROOT MAPDIR [--threads 1,2] [--breakdown N]\n";
    return 2;
  }
  const fs::path root = argv[1];
  const fs::path maps = argv[2];
  std::vector<unsigned> thread_counts{1, 2};
  std::size_t breakdown_files = 2000;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--threads") {
      thread_counts.clear();
      std::string list = argv[i + 1];
      for (std::size_t pos = 0; pos <= list.size();) {
        const std::size_t comma = std::min(list.find(',', pos), list.size());
        thread_counts.push_back(static_cast<unsigned>(std::stoul(list.substr(pos, comma - pos))));
        pos = comma + 1;
      }
    } else if (flag == "--breakdown") {
      breakdown_files = std::stoul(argv[i + 1]);
    }
  }
  try {
    fmt::print("## Argoverse-layout build, end to end\n\nInput: {} ({} train + {} val files)\n\n", root.string(),
               actseq::pipeline::list_argoverse_files(root / "train" / "data").size(),
               actseq::pipeline::list_argoverse_files(root / "val" / "data").size());
    fmt::print(
        "| threads | files | samples | wall s | files/s (wall) | CPU s | files per CPU s | load avg before | after "
        "|\n");
    fmt::print("|---|---|---|---|---|---|---|---|---|\n");
    for (const unsigned threads : thread_counts) {
      const fs::path out = fs::temp_directory_path() / fmt::format("actseq-bench-dataset-{}", threads);
      fs::remove_all(out);
      actseq::pipeline::ArgoverseBuildOptions options;
      options.root = root;
      options.maps_dir = maps;
      options.out = out;
      options.threads = threads;
      const std::string load_before = load_average();
      const double cpu_before = cpu_seconds();
      const auto start = Clock::now();
      const auto report = actseq::pipeline::build_argoverse_dataset(options);
      const double wall = since(start);
      const double cpu = cpu_seconds() - cpu_before;
      std::uint64_t samples = 0;
      for (const auto& s : report.manifest.splits) samples += s.samples;
      const double files = static_cast<double>(report.files_read);
      fmt::print("| {} | {} | {} | {:.1f} | {:.0f} | {:.1f} | {:.0f} | {} | {} |\n", threads, report.files_read,
                 samples, wall, files / wall, cpu, files / cpu, load_before, load_average());
      fs::remove_all(out);
    }
    if (breakdown_files > 0) breakdown(root, maps, breakdown_files);
  } catch (const actseq::Error& e) {
    std::cerr << "bench_dataset: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
