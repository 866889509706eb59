// A data-parallel training run's world and each rank's share of the work: the rank, world size and rendezvous from
// the command line or the Slurm environment, the epoch order's positions a rank renders and trains on, and the
// batch sizes that split evenly. The process group itself is predictor/process_group.hpp's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/process_group.hpp"

namespace actseq::training {

// What `actseq train` was told about its world (every field optional).
struct LaunchOptions {
  std::optional<unsigned> rank;
  std::optional<unsigned> world_size;
  bool slurm = false;       // rank and world size from SLURM_PROCID and SLURM_NTASKS (srun)
  std::string rendezvous;   // tcp://HOST:PORT or file:///PATH; else built from the master address and port
  std::string master_addr;  // else MASTER_ADDR from the environment
  std::optional<std::uint16_t> master_port;  // else MASTER_PORT, else 29500
  std::string interface_name;                // else GLOO_SOCKET_IFNAME
  double timeout_s = 1800;
};

// The environment variable's value, nullopt when unset (std::getenv behind it; tests pass a map).
using Environment = std::function<std::optional<std::string>(const std::string& name)>;
Environment process_environment();

inline constexpr std::uint16_t default_master_port = 29500;

// The world of this process: size 1 (a plain run) without --world-size or --slurm. --rank and --world-size go
// together; --slurm takes both from SLURM_PROCID / SLURM_NTASKS and refuses them given as well. The rendezvous is
// --rendezvous, or tcp://MASTER:PORT from --master-addr / MASTER_ADDR and --master-port / MASTER_PORT / 29500.
// ConfigError naming the option or variable for anything missing, malformed or out of range (WorldSpec::validate).
predictor::WorldSpec resolve_world(const LaunchOptions& launch, const Environment& environment);

// ConfigError unless the world size divides training.batch_size: every rank then trains on batch_size / size samples
// of each full global batch (epoch_samples need not divide: the last, shorter batch is split as evenly as it goes).
void check_world_divides(const predictor::ModelConfig& config, unsigned world_size);

// The positions of an epoch order of `order_size` entries that `rank` of `world_size` trains on, in order: the
// rank-th of world_size consecutive parts of every global batch (batch_size entries; the last one possibly fewer,
// its parts then differ by one and may be empty). Drawn in batches of batch_size / world_size, they are the rank's
// share of each global batch. Requires check_world_divides.
std::vector<std::size_t> rank_share(std::size_t order_size, std::size_t batch_size, unsigned rank, unsigned world_size);

}  // namespace actseq::training
