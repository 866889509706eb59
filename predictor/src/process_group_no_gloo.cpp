// ProcessGroup for a build without Gloo's headers (libgloo-dev): a run over several processes is refused with the
// package to install (process_group.hpp).
#include <fmt/format.h>

#include "actseq/core/error.hpp"
#include "actseq/predictor/process_group.hpp"

namespace actseq::predictor {

struct ProcessGroup::Parts {};

ProcessGroup::ProcessGroup(const WorldSpec& world) {
  world.validate();
  throw ExternalError(fmt::format(
      "rank {} of {}: this actseq was built without Gloo (install libgloo-dev and reconfigure) and trains in one "
      "process only",
      world.rank, world.size));
}
ProcessGroup::ProcessGroup(ProcessGroup&&) noexcept = default;
ProcessGroup& ProcessGroup::operator=(ProcessGroup&&) noexcept = default;
ProcessGroup::~ProcessGroup() = default;

unsigned ProcessGroup::rank() const { return 0; }
unsigned ProcessGroup::size() const { return 1; }
void ProcessGroup::sum(std::span<float> /*values*/) {}
void ProcessGroup::sum(std::span<double> /*values*/) {}
bool ProcessGroup::all(bool mine) { return mine; }

}  // namespace actseq::predictor
