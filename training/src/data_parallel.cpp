#include "actseq/training/data_parallel.hpp"

#include <fmt/format.h>

#include <cstdlib>

#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"

namespace actseq::training {

namespace {

// A whole number from the environment within [low, high]; ConfigError naming the variable otherwise.
std::int64_t environment_number(const Environment& environment, const std::string& name, std::int64_t low,
                                std::int64_t high) {
  const std::optional<std::string> text = environment(name);
  if (!text) throw ConfigError(fmt::format("train --slurm: {} is not set (run under srun, or drop --slurm)", name));
  const std::optional<std::int64_t> value = parse_int(*text);
  if (!value || *value < low || *value > high)
    throw ConfigError(fmt::format("train: {}='{}' is not a whole number in {}..{}", name, *text, low, high));
  return *value;
}

}  // namespace

Environment process_environment() {
  return [](const std::string& name) -> std::optional<std::string> {
    const char* value = std::getenv(name.c_str());  // NOLINT(concurrency-mt-unsafe): read before threads start
    if (value == nullptr) return std::nullopt;
    return std::string(value);
  };
}

predictor::WorldSpec resolve_world(const LaunchOptions& launch, const Environment& environment) {
  predictor::WorldSpec world;
  world.timeout_s = launch.timeout_s;
  if (launch.slurm) {
    if (launch.rank || launch.world_size)
      throw ConfigError("train: --slurm takes the rank and world size from Slurm: drop --rank and --world-size");
    constexpr std::int64_t kMaxTasks = 4096;
    world.size = static_cast<unsigned>(environment_number(environment, "SLURM_NTASKS", 1, kMaxTasks));
    world.rank = static_cast<unsigned>(environment_number(environment, "SLURM_PROCID", 0, kMaxTasks - 1));
  } else if (launch.rank.has_value() != launch.world_size.has_value()) {
    throw ConfigError("train: --rank and --world-size go together");
  } else if (launch.world_size) {
    world.size = *launch.world_size;
    world.rank = *launch.rank;
  }
  world.interface_name =
      launch.interface_name.empty() ? environment("GLOO_SOCKET_IFNAME").value_or("") : launch.interface_name;
  if (world.size > 1) {
    world.rendezvous = launch.rendezvous;
    if (world.rendezvous.empty()) {
      const std::string address =
          launch.master_addr.empty() ? environment("MASTER_ADDR").value_or("") : launch.master_addr;
      if (address.empty())
        throw ConfigError(
            "train: a run over several processes needs --rendezvous, --master-addr or MASTER_ADDR (under Slurm: "
            "export MASTER_ADDR=$(scontrol show hostnames \"$SLURM_JOB_NODELIST\" | head -n 1))");
      std::int64_t port = default_master_port;
      if (launch.master_port) {
        port = *launch.master_port;
      } else if (environment("MASTER_PORT")) {
        port = environment_number(environment, "MASTER_PORT", 1, 65535);
      }
      const bool ipv6 = address.find(':') != std::string::npos;
      world.rendezvous = ipv6 ? fmt::format("tcp://[{}]:{}", address, port) : fmt::format("tcp://{}:{}", address, port);
    }
  }
  world.validate();
  return world;
}

void check_world_divides(const predictor::ModelConfig& config, unsigned world_size) {
  if (world_size <= 1) return;
  if (config.training.batch_size % world_size != 0)
    throw ConfigError(fmt::format(
        "train: the world size {} must divide training.batch_size ({}): every rank trains on an equal share of each "
        "global batch",
        world_size, config.training.batch_size));
}

std::vector<std::size_t> rank_share(std::size_t order_size, std::size_t batch_size, unsigned rank,
                                    unsigned world_size) {
  std::vector<std::size_t> positions;
  positions.reserve(order_size / world_size + 1);
  for (std::size_t begin = 0; begin < order_size; begin += batch_size) {
    const std::size_t size = std::min(batch_size, order_size - begin);
    // Part boundaries floor(r * size / world): equal parts of a full batch, parts one apart of a short last one.
    for (std::size_t k = begin + rank * size / world_size; k < begin + (rank + 1) * size / world_size; ++k)
      positions.push_back(k);
  }
  return positions;
}

}  // namespace actseq::training
