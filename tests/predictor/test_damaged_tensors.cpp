// Damaged tensors never crash (#24 class 2): a weights.pt or checkpoint.pt whose tensor record is shorter than its
// tensor (the zip and model.json's hash otherwise in order) is one InputError naming the file and the record in
// every reader: load_weights, Network::load (predict, eval --model, replay, calibrate), load_checkpoint (--resume).
// Without the check LibTorch reads past the record's end.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_files.hpp"
#include "actseq/predictor/model_folder.hpp"
#include "actseq/predictor/network.hpp"
#include "actseq/predictor/tensor_archive.hpp"
#include "actseq/test/scratch_dir.hpp"
#include "actseq/test/tiny_model.hpp"
#include "actseq/test/zip_writer.hpp"

namespace actseq::predictor {
namespace {

namespace fs = std::filesystem;

ModelConfig tiny() { return parse_model_config(test::tiny_model_config(), "tiny"); }

// The largest record of an archive (a weight tensor) or the one of `size` bytes.
ZipRecord record_of(const std::string& bytes, std::uint64_t size = 0) {
  ZipRecord best;
  for (const ZipRecord& r : read_zip_records(bytes, "archive")) {
    if (size != 0 ? r.size == size : r.size > best.size) best = r;
  }
  return best;
}

// `path` with `record` cut to `new_size` bytes; returns the record's name.
std::string shorten(const fs::path& path, const ZipRecord& record, std::uint32_t new_size) {
  std::string bytes = read_file(path);
  EXPECT_TRUE(test::shorten_zip_record(bytes, record.name, new_size)) << record.name;
  write_file_atomically(path, bytes);
  return record.name;
}

template <typename Load>
void expect_refusal(Load load, const fs::path& file, const std::string& record) {
  try {
    load();
    ADD_FAILURE() << "read " << file;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.exit_code(), 3);
    EXPECT_EQ(what.rfind(file.string() + ": record \"" + record + "\" holds", 0), 0U) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(DamagedTensors, AShortWeightsRecordIsRefusedByEveryModelReader) {
  test::ScratchDir dir("damaged_weights");
  const ModelFolder folder(dir / "m");
  fs::create_directories(folder.root());
  ActionNet net(tiny());
  save_weights(net, folder.weights_file());
  folder.write_config(tiny());
  const ZipRecord largest = record_of(read_file(folder.weights_file()));
  const std::string name = shorten(folder.weights_file(), largest, static_cast<std::uint32_t>(largest.size / 2));
  folder.write_record(R"({"config": "tiny"})");  // model.json hashes the damaged file: only the record check is left

  ActionNet other(tiny());
  expect_refusal([&] { load_weights(other, folder.weights_file()); }, folder.weights_file(), name);
  expect_refusal([&] { Network::load(folder.root(), 1, CalibrationUse::off); }, folder.weights_file(), name);
  expect_refusal([&] { Network::load(folder.root(), 1, CalibrationUse::refit); }, folder.weights_file(), name);
  // One byte short is enough.
  save_weights(net, dir / "w.pt");
  shorten(dir / "w.pt", largest, static_cast<std::uint32_t>(largest.size - 1));
  expect_refusal([&] { load_weights(other, dir / "w.pt"); }, dir / "w.pt", name);
}

TEST(DamagedTensors, AShortRandomStateOrWeightRecordInACheckpointIsRefused) {
  test::ScratchDir dir("damaged_checkpoint");
  ActionNet net(tiny());
  torch::optim::Adam optimizer(net->parameters());
  const fs::path path = dir / "checkpoint.pt";
  save_checkpoint(net, optimizer, TrainingState{3, 11, 42}, path);
  const std::string intact = read_file(path);
  // The CPU generator's state (mt19937 plus normal-draw caches) is the one record of its size.
  const std::uint64_t generator_bytes = at::detail::getDefaultCPUGenerator().get_state().numel();
  const ZipRecord generator = record_of(intact, generator_bytes);
  ASSERT_FALSE(generator.name.empty()) << "no record of " << generator_bytes << " bytes";
  const std::string name = shorten(path, generator, 100);
  ActionNet other(tiny());
  torch::optim::Adam other_optimizer(other->parameters());
  expect_refusal([&] { load_checkpoint(other, other_optimizer, path); }, path, name);

  write_file_atomically(path, intact);
  const ZipRecord weight = record_of(intact);
  expect_refusal([&] { load_checkpoint(other, other_optimizer, path); }, path,
                 shorten(path, weight, static_cast<std::uint32_t>(weight.size / 3)));
  write_file_atomically(path, intact);
  EXPECT_EQ(load_checkpoint(other, other_optimizer, path).epochs_done, 3U);  // the intact file still loads
}

}  // namespace
}  // namespace actseq::predictor
