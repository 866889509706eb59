// SUMO harness throughput: recording (truth per vehicle per step) vs bare stepping of the same scenario, and two
// runs in parallel processes vs one. libsumo is a process-wide singleton, so every measurement is a forked child.
//
//   bench_sim [--scenario scenarios/arterial.json] [--duration 240] [--repeats 5] [--work DIR]
//
// Prints a Markdown table (results/bench_sim.md holds one, with the command that produced it).
#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/run.hpp"
#include "actseq/sim/scenario.hpp"
#include "actseq/sim/scenario_build.hpp"

namespace {

using namespace actseq;
using Clock = std::chrono::steady_clock;

// bare: step only; queries: step + the recorder's libsumo queries, results dropped; recording: the truth recorder.
enum class Mode { bare, queries, recording };

struct ChildResult {
  double wall_s = 0;
  double cpu_s = 0;  // user + system time of the child: less sensitive to other load on the machine than wall time
  std::size_t steps = 0;
  std::size_t vehicle_steps = 0;  // truth samples (recording mode only)
};

// One simulation in this (child) process: start, step to the end, close.
double cpu_seconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

ChildResult simulate(const sim::PreparedScenario& prepared, Mode mode) {
  sim::LibsumoSimulator sumo;
  const auto start = Clock::now();
  const double cpu_start = cpu_seconds();
  sumo.start(prepared.config);
  ChildResult result;
  if (mode != Mode::recording) {
    const auto steps = static_cast<std::size_t>(std::llround(prepared.duration_s / prepared.config.step_length_s));
    double checksum = 0;  // keeps the queries from being optimised away
    for (std::size_t k = 0; k < steps; ++k) {
      sumo.step();
      if (mode == Mode::bare) continue;
      for (const std::string& id : sumo.vehicle_ids()) {
        const sim::VehicleState state = sumo.vehicle_state(id);
        checksum += state.front_m.x() + static_cast<double>(state.lane_id.size());
        ++result.vehicle_steps;
      }
    }
    result.steps = steps + (checksum < -1e300 ? 1 : 0);
  } else {
    const sim::GroundTruth truth =
        sim::record_simulation(sumo, prepared.graph, prepared.duration_s, prepared.config.step_length_s);
    result.steps = truth.steps;
    result.vehicle_steps = truth.sample_count();
  }
  sumo.close();
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  result.cpu_s = cpu_seconds() - cpu_start;
  return result;
}

// Forks `count` children that simulate at the same time; returns their results and the wall time of the batch.
std::pair<std::vector<ChildResult>, double> run_children(const sim::PreparedScenario& prepared, Mode mode, int count) {
  std::vector<pid_t> pids;
  std::vector<int> read_ends;
  const auto start = Clock::now();
  std::fflush(stdout);  // a child would otherwise print the parent's buffered output again
  for (int i = 0; i < count; ++i) {
    int fds[2];
    if (::pipe(fds) != 0) throw IoError("pipe failed");
    const pid_t pid = ::fork();
    if (pid < 0) throw IoError("fork failed");
    if (pid == 0) {
      ::close(fds[0]);
      int code = 0;
      ChildResult r;
      try {
        r = simulate(prepared, mode);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_sim child: %s\n", e.what());
        code = 1;
      }
      const ssize_t written = ::write(fds[1], &r, sizeof r);
      ::_exit(written == static_cast<ssize_t>(sizeof r) ? code : 1);
    }
    ::close(fds[1]);
    pids.push_back(pid);
    read_ends.push_back(fds[0]);
  }
  std::vector<ChildResult> results(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const ssize_t got =
        ::read(read_ends[static_cast<std::size_t>(i)], &results[static_cast<std::size_t>(i)], sizeof(ChildResult));
    ::close(read_ends[static_cast<std::size_t>(i)]);
    int status = 0;
    ::waitpid(pids[static_cast<std::size_t>(i)], &status, 0);
    if (got != static_cast<ssize_t>(sizeof(ChildResult)) || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw ExternalError("a benchmark child failed");
  }
  return {results, std::chrono::duration<double>(Clock::now() - start).count()};
}

// Best of the repeats: on a shared machine other load only ever adds time, so the minimum is the closest to the
// cost of the code itself.
double best(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

int run(int argc, char** argv) {
  std::filesystem::path scenario_file = std::filesystem::path(ACTSEQ_SOURCE_DIR) / "scenarios" / "arterial.json";
  std::optional<double> duration_s;
  int repeats = 5;
  std::filesystem::path work = std::filesystem::temp_directory_path() / fmt::format("actseq_bench_sim_{}", ::getpid());
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--scenario")
      scenario_file = argv[i + 1];
    else if (key == "--duration")
      duration_s = std::atof(argv[i + 1]);
    else if (key == "--repeats")
      repeats = std::max(1, std::atoi(argv[i + 1]));
    else if (key == "--work")
      work = argv[i + 1];
    else
      throw ConfigError(fmt::format("bench_sim: unknown option {}", key));
  }
  const sim::Scenario scenario = sim::read_scenario(scenario_file);
  const sim::PreparedScenario prepared =
      sim::prepare_scenario(scenario, scenario.seed, duration_s.value_or(scenario.duration_s), work);

  // Bare and recording runs alternate, so drifting machine load hits both alike.
  std::vector<double> bare_s, bare_cpu_s;
  std::vector<double> query_s, query_cpu_s;
  std::vector<double> record_s, record_cpu_s;
  ChildResult recording;
  for (int r = 0; r < repeats; ++r) {
    const ChildResult bare = run_children(prepared, Mode::bare, 1).first[0];
    const ChildResult queries = run_children(prepared, Mode::queries, 1).first[0];
    recording = run_children(prepared, Mode::recording, 1).first[0];
    bare_s.push_back(bare.wall_s);
    bare_cpu_s.push_back(bare.cpu_s);
    query_s.push_back(queries.wall_s);
    query_cpu_s.push_back(queries.cpu_s);
    record_s.push_back(recording.wall_s);
    record_cpu_s.push_back(recording.cpu_s);
  }
  // One recording run alone vs two at once (each its own process).
  std::vector<double> one_s;
  std::vector<double> two_s;
  for (int r = 0; r < repeats; ++r) {
    one_s.push_back(run_children(prepared, Mode::recording, 1).second);
    two_s.push_back(run_children(prepared, Mode::recording, 2).second);
  }
  std::filesystem::remove_all(work);

  const double steps = static_cast<double>(recording.steps);
  const double bare = best(bare_s), bare_cpu = best(bare_cpu_s);
  const double queries = best(query_s), queries_cpu = best(query_cpu_s);
  const double record = best(record_s), record_cpu = best(record_cpu_s);
  const double one = best(one_s);
  const double two = best(two_s);
  double load[3] = {0, 0, 0};
  ::getloadavg(load, 3);
  std::printf(
      "scenario %s, %.0f simulated s (%zu steps), %zu vehicle-steps recorded, best of %d runs, %ld cores, "
      "load average %.1f\n\n",
      scenario.name.c_str(), prepared.duration_s, recording.steps, recording.vehicle_steps, repeats,
      ::sysconf(_SC_NPROCESSORS_ONLN), load[0]);
  std::printf("| measurement | wall s | CPU s | steps/s (CPU) | result |\n|---|---|---|---|---|\n");
  std::printf("| bare stepping (no queries) | %.2f | %.2f | %.0f | |\n", bare, bare_cpu, steps / bare_cpu);
  std::printf("| stepping + libsumo queries only | %.2f | %.2f | %.0f | |\n", queries, queries_cpu,
              steps / queries_cpu);
  std::printf(
      "| recording (truth every step) | %.2f | %.2f | %.0f | throughput ratio %.2f by CPU, %.2f by wall "
      "(target >= 0.75) |\n",
      record, record_cpu, steps / record_cpu, bare_cpu / record_cpu, bare / record);
  std::printf("| one recording run | %.2f | | | |\n", one);
  std::printf("| two recording runs in parallel processes | %.2f | | | speed-up %.2fx by wall (target >= 1.7x) |\n",
              two, 2.0 * one / two);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const actseq::Error& e) {
    std::fprintf(stderr, "bench_sim: %s\n", e.what());
    return e.exit_code();
  }
}
