// ProcessGroup over c10d's ProcessGroupGloo, with a TCPStore or FileStore for the rendezvous (process_group.hpp).
#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/predictor/process_group.hpp"

namespace actseq::predictor {

namespace {

// c10d's messages carry a C++ backtrace after their first line.
std::string first_line(const std::exception& e) {
  const std::string what = e.what();
  return what.substr(0, what.find('\n'));
}

bool is_loopback(const std::string& host) { return host == "localhost" || host == "::1" || host.starts_with("127."); }

std::shared_ptr<::gloo::transport::Device> gloo_device(const WorldSpec& world, const Rendezvous& rendezvous) {
  if (!world.interface_name.empty()) return c10d::ProcessGroupGloo::createDeviceForInterface(world.interface_name);
  if (rendezvous.kind == Rendezvous::Kind::tcp && is_loopback(rendezvous.host))
    return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

}  // namespace

struct ProcessGroup::Parts {
  WorldSpec world;
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;

  // Runs one collective; a peer that died or timed out becomes an ExternalError naming the run's rendezvous.
  void allreduce(torch::Tensor values) const {
    std::vector<torch::Tensor> tensors{std::move(values)};
    try {
      group->allreduce(tensors)->wait();
    } catch (const std::exception& e) {
      throw ExternalError(fmt::format("rank {} of {} ({}): a sum over the ranks failed: {}", world.rank, world.size,
                                      world.rendezvous, first_line(e)));
    }
  }
};

ProcessGroup::ProcessGroup(const WorldSpec& world) {
  world.validate();
  const Rendezvous rendezvous = parse_rendezvous(world.rendezvous);
  const auto timeout = std::chrono::milliseconds(static_cast<std::int64_t>(world.timeout_s * 1000));
  auto parts = std::make_unique<Parts>();
  parts->world = world;
  try {
    if (rendezvous.kind == Rendezvous::Kind::file) {
      parts->store = c10::make_intrusive<c10d::FileStore>(rendezvous.path, static_cast<int>(world.size));
      parts->store->setTimeout(timeout);
    } else {
      c10d::TCPStoreOptions options;
      options.port = rendezvous.port;
      options.isServer = world.rank == 0;
      options.numWorkers = world.size;
      options.waitWorkers = true;
      options.timeout = timeout;
      parts->store = c10::make_intrusive<c10d::TCPStore>(rendezvous.host, options);
    }
    auto options = c10d::ProcessGroupGloo::Options::create(timeout);
    options->devices.push_back(gloo_device(world, rendezvous));
    options->threads = 1;  // one message stream: the sums are one flat buffer per step
    parts->group = c10::make_intrusive<c10d::ProcessGroupGloo>(parts->store, static_cast<int>(world.rank),
                                                               static_cast<int>(world.size), options);
  } catch (const std::exception& e) {
    throw ExternalError(fmt::format("rank {} of {}: the rendezvous at {} failed: {}", world.rank, world.size,
                                    world.rendezvous, first_line(e)));
  }
  parts_ = std::move(parts);
}
ProcessGroup::ProcessGroup(ProcessGroup&&) noexcept = default;
ProcessGroup& ProcessGroup::operator=(ProcessGroup&&) noexcept = default;
ProcessGroup::~ProcessGroup() = default;

unsigned ProcessGroup::rank() const { return parts_->world.rank; }
unsigned ProcessGroup::size() const { return parts_->world.size; }

void ProcessGroup::sum(std::span<float> values) {
  if (values.empty()) return;
  parts_->allreduce(torch::from_blob(values.data(), {static_cast<std::int64_t>(values.size())}, torch::kFloat32));
}

void ProcessGroup::sum(std::span<double> values) {
  if (values.empty()) return;
  parts_->allreduce(torch::from_blob(values.data(), {static_cast<std::int64_t>(values.size())}, torch::kFloat64));
}

bool ProcessGroup::all(bool mine) {
  double failed = mine ? 0.0 : 1.0;
  sum(std::span<double>(&failed, 1));
  return failed == 0.0;
}

}  // namespace actseq::predictor
