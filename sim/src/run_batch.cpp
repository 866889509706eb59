// Run batches: a process pool on the calling thread, up to `jobs` simulation children at once, each waited for by
// the thread that forked it.
#include "actseq/sim/run_batch.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <cerrno>
#include <iostream>
#include <map>
#include <set>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/folder_lock.hpp"
#include "actseq/sim/child_process.hpp"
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
  const SimulationRun run = run_into(scenario, options, dir, {}, RunFolderWrite::in_place);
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

fs::path log_path(const fs::path& dir) { return dir.string() + ".log"; }
fs::path error_path(const fs::path& dir) { return dir.string() + ".error"; }

// Which of `running` has ended (blocks until one has), found without reaping it so that wait_child() still does.
// A child that is not ours (an embedding program's) or a failing waitid falls back to the oldest of ours.
struct RunningChild {
  std::size_t index;  // into the pending seeds
  pid_t pid;
};

std::size_t index_of_next_to_end(const std::vector<RunningChild>& running) {
  siginfo_t info{};
  while (::waitid(P_ALL, 0, &info, WEXITED | WNOWAIT) != 0)
    if (errno != EINTR) return 0;
  for (std::size_t i = 0; i < running.size(); ++i)
    if (running[i].pid == info.si_pid) return i;
  return 0;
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
  // A process pool driven by this one thread: no other thread of ours exists while it forks, so no child can
  // inherit a lock held mid-operation (a thread pool forking from its workers hung children in ASan's allocator
  // and thread registry, taken by a sibling thread starting or ending). The children's parent-death signal follows
  // this thread, which outlives them all.
  std::vector<RunningChild> running;
  std::map<std::size_t, std::string> failures;  // by index into `pending`: the lowest is thrown
  std::size_t next = 0;
  std::size_t done = 0;
  while (!running.empty() || (next < pending.size() && failures.empty())) {
    while (running.size() < options.jobs && next < pending.size() && failures.empty()) {
      const std::uint64_t seed = options.seeds[pending[next]];
      const fs::path& dir = dirs[pending[next]];
      fs::create_directories(dir);
      fs::remove(log_path(dir));
      fs::remove(error_path(dir));
      try {
        const pid_t pid = fork_child([&] { return simulate_into(scenario, seed, options.duration_s, dir); },
                                     log_path(dir), error_path(dir));
        running.push_back({next, pid});
      } catch (const ExternalError& e) {  // fork refused: the children already running are still waited for
        failures.emplace(next, fmt::format("simulation of seed {} failed: {}", seed, e.what()));
      }
      ++next;
    }
    if (running.empty()) break;
    const auto finished = running.begin() + static_cast<std::ptrdiff_t>(index_of_next_to_end(running));
    const std::size_t k = finished->index;
    const int status = wait_child(finished->pid);
    running.erase(finished);
    const std::uint64_t seed = options.seeds[pending[k]];
    const fs::path& dir = dirs[pending[k]];
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      failures.emplace(k, fmt::format("simulation of seed {} failed: {}", seed,
                                      why_child_failed(status, error_path(dir), log_path(dir))));
      continue;
    }
    ++done;
    if (!options.quiet) std::cerr << fmt::format("sim: seed {} done ({}/{})\n", seed, done, pending.size());
  }
  if (!failures.empty()) throw ExternalError(failures.begin()->second);
  return dirs;
}

}  // namespace actseq::sim
