// Labeler throughput end to end: read an Argoverse CSV, smooth, assign lanes, extract actions, write labels.csv,
// for every file of a folder of 5 s windows (bench/make_labeler_bench_data.sh makes them from SUMO).
//
//   bench_labeler --data build/bench_labeler_data [--threads 1,2] [--files N] [--repeats 3] [--out DIR]
//
// Per thread count: points (samples of labelled tracks) per second of wall time and per CPU second (user + system,
// less sensitive to other load on the machine), the speed-up over one thread; then a one-thread breakdown by stage,
// HMM states per step and the peak RSS. Files are processed in parallel (TBB, one arena of N threads; a file's
// tracks in parallel too).
#include <fmt/format.h>
#include <sys/resource.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/data/argoverse_csv.hpp"
#include "actseq/labeler/label_io.hpp"
#include "actseq/labeler/labeler.hpp"
#include "actseq/map/readers.hpp"

namespace {

using namespace actseq;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto s = [](const timeval& tv) {
    return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec);
  };
  return s(usage.ru_utime) + s(usage.ru_stime);
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

struct Options {
  fs::path data = "build/bench_labeler_data";
  std::vector<unsigned> threads = {1, 2};
  std::size_t files = 0;  // 0: all
  int repeats = 3;
  fs::path out = fs::temp_directory_path() / "actseq_bench_labeler";
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw ConfigError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--data") {
      o.data = value();
    } else if (arg == "--threads") {
      o.threads.clear();
      std::string list = value();
      for (std::size_t at = 0; at <= list.size();) {
        const std::size_t comma = std::min(list.find(',', at), list.size());
        const auto n = parse_int(std::string_view(list).substr(at, comma - at));
        if (!n || *n < 1) throw ConfigError("--threads: expected a list like 1,2");
        o.threads.push_back(static_cast<unsigned>(*n));
        at = comma + 1;
      }
    } else if (arg == "--files") {
      const auto n = parse_int(value());
      if (!n || *n < 1) throw ConfigError("--files: expected a positive count");
      o.files = static_cast<std::size_t>(*n);
    } else if (arg == "--repeats") {
      const auto n = parse_int(value());
      if (!n || *n < 1) throw ConfigError("--repeats: expected a positive count");
      o.repeats = static_cast<int>(*n);
    } else if (arg == "--out") {
      o.out = value();
    } else {
      throw ConfigError("unknown argument " + arg +
                        " (usage: bench_labeler --data DIR [--threads 1,2] [--files N] [--repeats R] [--out DIR])");
    }
  }
  return o;
}

struct FileResult {
  std::size_t points = 0, tracks = 0, labelable = 0, hmm_states = 0, max_hmm_states = 0;
};

// The whole labeler on one file, as `actseq label --agents all` does it.
FileResult label_file(const map::LaneGraph& graph, const fs::path& csv, const fs::path& out) {
  const data::Scene scene = data::read_argoverse_csv(csv);
  const auto labels = labeler::label_scene(graph, scene, labeler::LabelerParams{}, labeler::AgentSelection::all);
  labeler::write_labels_csv(graph, labels, out);
  FileResult r;
  for (const auto& t : labels) {
    r.points += t.steps.size();
    r.tracks += 1;
    r.labelable += t.labelable;
    r.hmm_states += t.hmm_states;
    r.max_hmm_states = std::max(r.max_hmm_states, t.max_hmm_states);
  }
  return r;
}

struct Run {
  double wall_s = 0, cpu_s = 0;
  FileResult total;
};

Run run_all(const map::LaneGraph& graph, const std::vector<fs::path>& files, const fs::path& out_dir,
            unsigned threads) {
  std::vector<FileResult> results(files.size());
  const double cpu0 = cpu_seconds();
  const auto start = Clock::now();
  tbb::task_arena arena(static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, files.size(), [&](std::size_t i) {
      results[i] = label_file(graph, files[i], out_dir / (files[i].stem().string() + "_labels.csv"));
    });
  });
  Run run;
  run.wall_s = seconds_since(start);
  run.cpu_s = cpu_seconds() - cpu0;
  for (const auto& r : results) {
    run.total.points += r.points;
    run.total.tracks += r.tracks;
    run.total.labelable += r.labelable;
    run.total.hmm_states += r.hmm_states;
    run.total.max_hmm_states = std::max(run.total.max_hmm_states, r.max_hmm_states);
  }
  return run;
}

// One thread, stage by stage (the stages of label_track, timed separately).
void breakdown(const map::LaneGraph& graph, const std::vector<fs::path>& files, const fs::path& out_dir) {
  double read_s = 0, smooth_s = 0, assign_s = 0, extract_s = 0, write_s = 0;
  std::size_t points = 0;
  const labeler::LabelerParams params;
  for (const auto& file : files) {
    auto t = Clock::now();
    const data::Scene scene = data::read_argoverse_csv(file);
    read_s += seconds_since(t);
    std::vector<labeler::TrackLabels> labels;
    for (const auto& track : scene.tracks) {
      if (track.samples.size() < 2 || track.duration_s() < params.track.min_duration_s) continue;
      labeler::TrackLabels out;
      out.track_id = track.id;
      t = Clock::now();
      const auto states = labeler::smooth_track(track.samples, params.smoother);
      smooth_s += seconds_since(t);
      out.steps.resize(states.size());
      for (std::size_t k = 0; k < states.size(); ++k) out.steps[k].state = states[k];
      t = Clock::now();
      const auto assigned = labeler::assign_lanes(graph, states, params.lanes);
      assign_s += seconds_since(t);
      if (const auto* path = std::get_if<labeler::LanePath>(&assigned)) {
        for (std::size_t k = 0; k < states.size(); ++k) out.steps[k].lane = path->lanes[k];
        t = Clock::now();
        const auto extracted = labeler::extract_actions(graph, track.samples, states, *path, params);
        extract_s += seconds_since(t);
        if (const auto* actions = std::get_if<labeler::ExtractedActions>(&extracted))
          for (std::size_t k = 0; k < states.size(); ++k) out.steps[k].action = actions->actions[k];
      }
      points += states.size();
      labels.push_back(std::move(out));
    }
    t = Clock::now();
    labeler::write_labels_csv(graph, labels, out_dir / (file.stem().string() + "_labels.csv"));
    write_s += seconds_since(t);
  }
  const double total = read_s + smooth_s + assign_s + extract_s + write_s;
  fmt::print(
      "\nOne thread by stage ({} points, {:.2f} s):\n\n| stage | s | us/point | share |\n| --- | --- | --- | --- |\n",
      points, total);
  for (const auto& [name, s] : {std::pair{"read CSV", read_s},
                                {"smooth (RTS)", smooth_s},
                                {"assign lanes (HMM)", assign_s},
                                {"extract actions", extract_s},
                                {"write labels.csv", write_s}})
    fmt::print("| {} | {:.3f} | {:.2f} | {:.0f} % |\n", name, s, 1e6 * s / static_cast<double>(points),
               100 * s / total);
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(o.data / "windows"))
    if (entry.path().extension() == ".csv") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (o.files > 0 && files.size() > o.files) files.resize(o.files);
  if (files.empty())
    throw InputError((o.data / "windows").string() + ": no CSV files (run bench/make_labeler_bench_data.sh)");
  fs::create_directories(o.out);

  auto start = Clock::now();
  const map::LoadedMap loaded = map::read_map(o.data / "grid.net.xml");
  fmt::print("map: {} lanes, read in {:.2f} s; {} files\n\n", loaded.graph.size(), seconds_since(start), files.size());

  fmt::print(
      "| threads | points | wall s | points/s (wall) | points per CPU s | speed-up (wall) |\n"
      "| --- | --- | --- | --- | --- | --- |\n");
  double one_thread_rate = 0;
  Run last;
  for (unsigned threads : o.threads) {
    Run best;
    for (int r = 0; r < o.repeats; ++r) {  // the best of the repeats: the least disturbed by other load
      const Run run = run_all(loaded.graph, files, o.out, threads);
      if (r == 0 || run.wall_s < best.wall_s) best = run;
    }
    const double rate = static_cast<double>(best.total.points) / best.wall_s;
    if (threads == 1) one_thread_rate = rate;
    fmt::print("| {} | {} | {:.2f} | {:.0f} | {:.0f} | {} |\n", threads, best.total.points, best.wall_s, rate,
               static_cast<double>(best.total.points) / best.cpu_s,
               one_thread_rate > 0 ? fmt::format("{:.2f}x", rate / one_thread_rate) : "-");
    last = best;
  }
  fmt::print(
      "\ntracks: {} ({} labelable, {:.2f} %); HMM states per step: mean {:.2f}, max {}\n", last.total.tracks,
      last.total.labelable, 100.0 * static_cast<double>(last.total.labelable) / static_cast<double>(last.total.tracks),
      static_cast<double>(last.total.hmm_states) / static_cast<double>(last.total.points), last.total.max_hmm_states);
  breakdown(loaded.graph, files, o.out);
  fmt::print("\npeak RSS: {:.1f} MB\n", peak_rss_mb());
  return 0;
} catch (const actseq::Error& e) {
  std::fprintf(stderr, "bench_labeler: %s\n", e.what());
  return e.exit_code();
}
