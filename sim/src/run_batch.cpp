// Run batches: parallel_for over the seeds, each worker forking one simulation child at a time (one fork at a time
// in the whole batch) and waiting for it.
#include "actseq/sim/run_batch.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <iostream>
#include <mutex>
#include <set>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/sim/child_process.hpp"
#include "actseq/sim/libsumo_simulator.hpp"
#include "actseq/sim/run.hpp"
#include "actseq/sim/scenario.hpp"

namespace actseq::sim {

namespace fs = std::filesystem;

void RunBatchOptions::validate() const {
  if (seeds.empty()) throw ConfigError("no seeds given");
  if (std::set<std::uint64_t>(seeds.begin(), seeds.end()).size() != seeds.size())
    throw ConfigError("a seed is listed twice (each seed is one simulation; its windows would count twice)");
  if (jobs == 0 || jobs > max_batch_jobs)
    throw ConfigError(fmt::format("jobs must be between 1 and {}, got {}", max_batch_jobs, jobs));
  if (!fs::exists(scenario)) throw ConfigError("scenario file not found: " + scenario.string());
  if (duration_s && !(*duration_s > 0)) throw ConfigError("duration must be positive");
}

namespace {

// What `actseq sim run --noise 0 --bias 0 --drop 0` does: the checks add their own noise to one noise-free run.
int simulate_into(const Scenario& scenario, std::uint64_t seed, std::optional<double> duration_s, const fs::path& dir) {
  RunOptions options;
  options.seed = seed;
  options.duration_s = duration_s;
  options.noise.position_sigma_m = 0;
  options.noise.bias_sigma_m = 0;
  options.noise.drop_probability = 0;
  options.work_dir = dir / "sumo";
  LibsumoSimulator simulator;
  const SimulationRun run = run_scenario(scenario, options, simulator);
  write_run(run, dir);
  std::fprintf(stderr, "sim: %s seed %llu: %zu vehicles, %zu steps; wrote %s\n", run.scenario_name.c_str(),
               static_cast<unsigned long long>(run.draws.seed), run.truth.vehicles.size(), run.truth.steps,
               dir.c_str());
  return 0;
}

// The child's own line when it wrote one, else how it ended.
std::string why_child_failed(int status, const fs::path& error_file, const fs::path& log) {
  std::string line;
  try {
    line = read_file(error_file);
  } catch (const Error&) {
  }
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  if (!line.empty()) return line;
  return fmt::format("{} (see {})", describe_wait_status(status), log.string());
}

}  // namespace

std::vector<fs::path> run_batch(const RunBatchOptions& options, const fs::path& work_dir) {
  options.validate();
  const Scenario scenario = read_scenario(options.scenario);
  const FolderLock lock(work_dir, "simulated into");
  std::vector<fs::path> dirs;
  std::vector<std::size_t> pending;  // indices into options.seeds
  for (std::size_t i = 0; i < options.seeds.size(); ++i) {
    const fs::path dir = work_dir / fmt::format("seed-{}", options.seeds[i]);
    dirs.push_back(dir);
    if (fs::exists(dir / "manifest.json")) {
      if (!options.quiet)
        std::cerr << fmt::format("sim: seed {} already simulated in {}, reused\n", options.seeds[i], dir.string());
      continue;
    }
    pending.push_back(i);
  }
  // A child inherits every lock that another thread holds at the fork (ASan's allocator lock deadlocked a child),
  // so workers do all their own work under this mutex and release it only while they wait for their child: a fork
  // then happens while every other worker is blocked in waitpid or on the mutex, holding nothing.
  std::mutex mutex;
  std::size_t done = 0;
  parallel_for(pending.size(), options.jobs, [&](std::size_t k) {
    std::unique_lock guard(mutex);
    const std::uint64_t seed = options.seeds[pending[k]];
    const fs::path& dir = dirs[pending[k]];
    const fs::path log = dir.string() + ".log";
    const fs::path error_file = dir.string() + ".error";
    fs::create_directories(dir);
    fs::remove(log);
    fs::remove(error_file);
    const pid_t pid =
        fork_child([&] { return simulate_into(scenario, seed, options.duration_s, dir); }, log, error_file);
    guard.unlock();
    const int status = wait_child(pid);
    guard.lock();
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw ExternalError(
          fmt::format("simulation of seed {} failed: {}", seed, why_child_failed(status, error_file, log)));
    ++done;
    if (!options.quiet) std::cerr << fmt::format("sim: seed {} done ({}/{})\n", seed, done, pending.size());
  });
  return dirs;
}

}  // namespace actseq::sim
