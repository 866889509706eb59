#include "actseq/predictor/model_files.hpp"

#include <ATen/CPUGeneratorImpl.h>
#include <fmt/format.h>

#include <map>
#include <sstream>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/tensor_archive.hpp"

namespace actseq::predictor {

namespace {

// Parameters and buffers (batch-norm running statistics) by name: what a state dict holds.
std::map<std::string, torch::Tensor> state_of(ActionNet& net) {
  std::map<std::string, torch::Tensor> state;
  for (const auto& item : net->named_parameters()) state[item.key()] = item.value();
  for (const auto& item : net->named_buffers()) state[item.key()] = item.value();
  return state;
}

std::string shape_text(const torch::Tensor& t) {
  std::vector<std::string> sizes;
  for (std::int64_t s : t.sizes()) sizes.push_back(std::to_string(s));
  return fmt::format("[{}]", fmt::join(sizes, ", "));
}

}  // namespace

void save_weights(ActionNet& net, const std::filesystem::path& path) {
  c10::Dict<std::string, torch::Tensor> dict;
  for (const auto& [name, tensor] : state_of(net)) dict.insert(name, tensor.detach().clone());
  const std::vector<char> bytes = torch::pickle_save(dict);
  write_file_atomically(path, std::string_view(bytes.data(), bytes.size()));
}

void load_weights(ActionNet& net, const std::filesystem::path& path) {
  const std::string text = read_file(path);
  const std::string source = path.string();
  check_tensor_archive(text, source);  // LibTorch reads past a short tensor record: refuse it first
  torch::IValue value;
  try {
    value = torch::pickle_load(std::vector<char>(text.begin(), text.end()));
  } catch (const c10::Error&) {
    throw InputError(source, std::nullopt, "not a weights file (truncated or damaged: torch cannot read it)");
  }
  if (!value.isGenericDict()) throw InputError(source, std::nullopt, "not a weights file (no state dict inside)");
  std::map<std::string, torch::Tensor> stored;
  for (const auto& entry : value.toGenericDict()) {
    if (!entry.key().isString() || !entry.value().isTensor()) {
      throw InputError(source, std::nullopt, "not a weights file (a state dict maps names to tensors)");
    }
    stored[entry.key().toStringRef()] = entry.value().toTensor();
  }
  std::map<std::string, torch::Tensor> own = state_of(net);
  for (const auto& [name, tensor] : own) {
    auto it = stored.find(name);
    if (it == stored.end()) {
      throw InputError(source, std::nullopt,
                       fmt::format("has no tensor \"{}\": it was trained with another configuration", name));
    }
    if (!it->second.sizes().equals(tensor.sizes()) || it->second.scalar_type() != tensor.scalar_type()) {
      throw InputError(source, std::nullopt,
                       fmt::format("tensor \"{}\" is {} {}, the configuration needs {} {}", name,
                                   shape_text(it->second), c10::toString(it->second.scalar_type()), shape_text(tensor),
                                   c10::toString(tensor.scalar_type())));
    }
  }
  for (const auto& [name, tensor] : stored) {
    if (own.count(name) == 0) {
      throw InputError(source, std::nullopt,
                       fmt::format("has a tensor \"{}\" the configuration does not: another configuration", name));
    }
  }
  torch::NoGradGuard no_grad;
  for (auto& [name, tensor] : own) tensor.copy_(stored.at(name));
}

void save_checkpoint(ActionNet& net, torch::optim::Adam& optimizer, const TrainingState& state,
                     const std::filesystem::path& path) {
  torch::serialize::OutputArchive archive;
  torch::serialize::OutputArchive model_archive;
  net->save(model_archive);
  archive.write("model", model_archive);
  torch::serialize::OutputArchive optimizer_archive;
  optimizer.save(optimizer_archive);
  archive.write("optimizer", optimizer_archive);
  archive.write("epochs_done", torch::tensor(static_cast<std::int64_t>(state.epochs_done)));
  archive.write("seed", torch::tensor(static_cast<std::int64_t>(state.seed)));
  archive.write("dataset_hash", torch::tensor(static_cast<std::int64_t>(state.dataset_hash)));
  archive.write("generator", at::detail::getDefaultCPUGenerator().get_state());
  std::ostringstream bytes;
  archive.save_to(bytes);
  write_file_atomically(path, bytes.str());
}

TrainingState load_checkpoint(ActionNet& net, torch::optim::Adam& optimizer, const std::filesystem::path& path) {
  const std::string text = read_file(path);
  check_tensor_archive(text, path.string());  // a short tensor or random-state record is refused, not read past
  TrainingState state;
  try {
    std::istringstream bytes(text);
    torch::serialize::InputArchive archive;
    archive.load_from(bytes);
    torch::serialize::InputArchive model_archive;
    archive.read("model", model_archive);
    net->load(model_archive);
    torch::serialize::InputArchive optimizer_archive;
    archive.read("optimizer", optimizer_archive);
    optimizer.load(optimizer_archive);
    torch::Tensor value;
    archive.read("epochs_done", value);
    state.epochs_done = static_cast<std::uint64_t>(value.item<std::int64_t>());
    archive.read("seed", value);
    state.seed = static_cast<std::uint64_t>(value.item<std::int64_t>());
    archive.read("dataset_hash", value);
    state.dataset_hash = static_cast<std::uint64_t>(value.item<std::int64_t>());
    torch::Tensor generator;
    archive.read("generator", generator);
    at::Generator default_generator = at::detail::getDefaultCPUGenerator();
    default_generator.set_state(generator);
  } catch (const c10::Error& e) {
    // c10 messages span many lines (a C++ backtrace): the first one says what went wrong.
    const std::string what = e.what_without_backtrace();
    throw InputError(path.string(), std::nullopt,
                     fmt::format("not a checkpoint of this configuration ({})", what.substr(0, what.find('\n'))));
  }
  return state;
}

}  // namespace actseq::predictor
