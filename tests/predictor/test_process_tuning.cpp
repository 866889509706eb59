// The start-up tuning of every actseq binary (core/process_tuning.hpp: memory kept for reuse between batches,
// OpenBLAS threads restarted to sleep when idle) changes no number: the CPU network's predictions for batches of
// several sizes, and its weights after a few training steps, are bit-for-bit those of an untuned process.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "actseq/core/process_tuning.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_config.hpp"

namespace actseq::predictor {
namespace {

// configs/cpu.json, the size the tuning is for: its fully connected layers are large enough for OpenBLAS to split
// a product over two threads, whose number decides the order of the sums.
ModelConfig cpu_config() { return read_model_config(std::string(ACTSEQ_SOURCE_DIR) + "/configs/cpu.json"); }

torch::Tensor rasters(const ModelConfig& c, std::int64_t batch, std::uint64_t seed) {
  torch::manual_seed(seed);
  return torch::rand({batch, 5, 7, c.resolution_px, c.resolution_px});
}

// Softmax outputs for batches of different sizes in turn through one network: each size reuses memory that the
// one before left behind.
std::vector<torch::Tensor> predictions(const ModelConfig& config) {
  torch::manual_seed(5);
  ActionNet net(config);
  net->eval();
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> out;
  for (const std::int64_t batch : {64, 17, 1, 50})
    out.push_back(torch::softmax(net->forward(rasters(config, batch, static_cast<std::uint64_t>(batch))), -1));
  return out;
}

// The weights after a few Adam steps on batches of two sizes (forward, backward, step: the training path).
std::map<std::string, torch::Tensor> trained_weights(const ModelConfig& config) {
  torch::manual_seed(7);
  ActionNet net(config);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  net->train();
  for (const std::int64_t batch : {32, 9}) {
    const torch::Tensor input = rasters(config, batch, 100 + static_cast<std::uint64_t>(batch));
    const torch::Tensor labels = torch::randint(0, 5, {batch, 30}, torch::kLong);
    adam.zero_grad();
    const torch::Tensor loss =
        torch::nn::functional::cross_entropy(net->forward(input).reshape({-1, 5}), labels.reshape({-1}));
    loss.backward();
    adam.step();
  }
  std::map<std::string, torch::Tensor> weights;
  for (const auto& item : net->named_parameters()) weights.emplace(item.key(), item.value().detach().clone());
  return weights;
}

TEST(ProcessTuning, PredictionsAndTrainedWeightsAreBitForBitThoseOfAnUntunedProcess) {
  torch::set_num_threads(2);
  const ModelConfig config = cpu_config();
  // Each test runs in its own process (gtest_discover_tests): here the allocator and OpenBLAS are untouched.
  const std::vector<torch::Tensor> untuned_predictions = predictions(config);
  const std::map<std::string, torch::Tensor> untuned_weights = trained_weights(config);

  tune_process_for_batches();
  tune_process_for_batches();  // a second call (another binary's main, a benchmark) changes nothing either
  const std::vector<torch::Tensor> tuned_predictions = predictions(config);
  ASSERT_EQ(tuned_predictions.size(), untuned_predictions.size());
  for (std::size_t b = 0; b < tuned_predictions.size(); ++b)
    EXPECT_TRUE(torch::equal(tuned_predictions[b], untuned_predictions[b])) << "batch " << b;
  const std::map<std::string, torch::Tensor> tuned_weights = trained_weights(config);
  for (const auto& [name, tensor] : untuned_weights) EXPECT_TRUE(torch::equal(tensor, tuned_weights.at(name))) << name;

  // Not trivially equal: another seed of the same steps gives other weights.
  torch::manual_seed(8);
  EXPECT_FALSE(torch::equal(ActionNet(config)->named_parameters()["output.weight"], tuned_weights.at("output.weight")));
}

}  // namespace
}  // namespace actseq::predictor
