// Batches of scenario runs: one scenario over several seeds, each simulation in its own child process (libsumo
// allows one simulation per process), the run folders reused when already complete.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

namespace actseq::sim {

struct RunBatchOptions {
  std::filesystem::path scenario;
  std::vector<std::uint64_t> seeds;
  std::optional<double> duration_s;  // default: the scenario's
  unsigned jobs = 2;                 // simulations (processes) at once, 1 .. max_batch_jobs
  bool quiet = false;                // no "seed S done" lines on stderr

  static constexpr unsigned max_batch_jobs = 256;
  void validate() const;  // throws ConfigError
};

// Noise-free runs (no detector noise; the driver behaviour of the recording as `sim run`) into
// `work_dir/seed-<S>/`, each logged to `work_dir/seed-<S>.log`; returns the folders in seed order. A folder that
// already holds a manifest.json is reused (resume). The scenario file is read once, here, before any child starts.
// When runs fail, no further run starts and the error of the first failing seed in the list is thrown, as an
// ExternalError naming the seed and the child's error line (or how it died). `work_dir` is locked for the batch.
std::vector<std::filesystem::path> run_batch(const RunBatchOptions& options, const std::filesystem::path& work_dir);

}  // namespace actseq::sim
