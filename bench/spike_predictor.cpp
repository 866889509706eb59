// The step-7 spike: how fast do candidate networks train and infer on this CPU, so the CPU default can be chosen
// from measurements (results/predictor_spike.md). Speed only, on random inputs of the real shape; the quality
// half of the spike (mAP after a fixed training budget on real data) is `actseq train` with each candidate's
// config (scripts/spike_predictor_quality.sh).
//
//   spike_predictor [--threads 2] [--seconds 8] [--only NAME] [--paper configs/paper.json] > table.md
#include <ATen/Parallel.h>
#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <tuple>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/predictor/action_net.hpp"
#include "actseq/predictor/model_config.hpp"

namespace {

using actseq::predictor::ActionNet;
using actseq::predictor::LayerKind;
using actseq::predictor::LayerSpec;
using actseq::predictor::ModelConfig;
using Clock = std::chrono::steady_clock;

struct Candidate {
  ModelConfig config;
  std::size_t batch = 64;
  bool channels_last = false;
};

// The CPU family: a strided stem, 2D stages down to 32x32, then early fusion (3D, 5 -> 3 frames), 2D stages down to
// 8x8, late fusion (3D, 3 -> 1 frame) and one hidden layer of 256. 3D convolutions only once the map is <= 32x32.
ModelConfig cpu_family(int resolution, int stem_stride, int width) {
  ModelConfig c;
  c.name = fmt::format("r{}-s{}-w{}", resolution, stem_stride, width);
  c.resolution_px = resolution;
  auto conv2d = [](int channels, int kernel = 3, int stride = 1) {
    return LayerSpec{LayerKind::conv2d, channels, kernel, 3, stride};
  };
  auto conv3d = [](int channels) { return LayerSpec{LayerKind::conv3d, channels, 3, 3, 1}; };
  const LayerSpec pool{LayerKind::maxpool2d, 0, 3, 3, 1};
  c.layers.push_back(conv2d(width, 5, stem_stride));
  int size = (resolution - 1) / stem_stride + 1;
  while (size > 32) {
    c.layers.push_back(conv2d(width));
    c.layers.push_back(pool);
    size /= 2;
  }
  c.layers.push_back(conv3d(2 * width));
  if (size > 4) {
    c.layers.push_back(pool);
    size /= 2;
  }
  while (size > 8) {
    c.layers.push_back(conv2d(2 * width));
    c.layers.push_back(pool);
    size /= 2;
  }
  c.layers.push_back(conv3d(4 * width));
  if (size > 4) c.layers.push_back(pool);
  c.hidden = {256};
  c.training.epoch_samples = 20000;  // the quality runs: 3 epochs of 20,000 samples, 4,000 validation samples
  c.training.epochs = 3;
  c.training.validation_samples = 4000;
  c.validate();
  return c;
}

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

torch::Tensor random_input(const ModelConfig& c, std::size_t batch) {
  return torch::rand({static_cast<long>(batch), 5, 7, c.resolution_px, c.resolution_px});
}

// Training samples/s: forward + backward + Adam step, after two warm-up steps, for at least `seconds`.
double training_rate(ActionNet& net, const Candidate& candidate, double seconds) {
  net->train();
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-4));
  torch::Tensor input = random_input(candidate.config, candidate.batch);
  torch::Tensor labels = torch::randint(0, 5, {static_cast<long>(candidate.batch), 30}, torch::kLong);
  auto step = [&] {
    adam.zero_grad();
    torch::Tensor logits = net->forward(input);
    torch::Tensor loss = torch::nn::functional::cross_entropy(logits.reshape({-1, 5}), labels.reshape({-1}));
    loss.backward();
    adam.step();
  };
  step();
  step();
  std::size_t steps = 0;
  const auto start = Clock::now();
  while (steps < 3 || seconds_since(start) < seconds) {
    step();
    ++steps;
  }
  return static_cast<double>(steps * candidate.batch) / seconds_since(start);
}

// Median and 95th percentile of the inference time of one batch of 50 (one scene), in ms.
std::pair<double, double> inference_ms(ActionNet& net, const Candidate& candidate, double seconds) {
  net->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor input = random_input(candidate.config, 50);
  net->forward(input);
  std::vector<double> times;
  const auto begin = Clock::now();
  while (times.size() < 3 || (times.size() < 20 && seconds_since(begin) < seconds)) {
    const auto start = Clock::now();
    net->forward(input);
    times.push_back(seconds_since(start) * 1000);
  }
  std::sort(times.begin(), times.end());
  return {times[times.size() / 2], times[times.size() * 95 / 100]};
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2;
  double seconds = 8;
  std::string only;
  std::string paper = "configs/paper.json";
  std::string write_configs;  // a folder: write each candidate's config (for the quality runs) and stop
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--threads") threads = std::atoi(argv[i + 1]);
    if (flag == "--seconds") seconds = std::atof(argv[i + 1]);
    if (flag == "--only") only = argv[i + 1];
    if (flag == "--paper") paper = argv[i + 1];
    if (flag == "--write-configs") write_configs = argv[i + 1];
    if (flag == "--mkldnn") at::globalContext().setUserEnabledMkldnn(std::string(argv[i + 1]) == "on");
  }
  torch::set_num_threads(threads);
  torch::manual_seed(1);

  std::vector<Candidate> candidates;
  candidates.push_back({actseq::predictor::read_model_config(paper), 32, false});
  for (const auto& [resolution, stride, width] : std::vector<std::tuple<int, int, int>>{{64, 2, 8},
                                                                                        {64, 2, 16},
                                                                                        {64, 4, 8},
                                                                                        {64, 4, 16},
                                                                                        {64, 4, 32},
                                                                                        {96, 4, 8},
                                                                                        {96, 4, 16},
                                                                                        {128, 4, 8},
                                                                                        {128, 4, 16}}) {
    candidates.push_back({cpu_family(resolution, stride, width), 64, false});
  }
  for (std::size_t batch : {32, 128}) candidates.push_back({cpu_family(64, 4, 16), batch, false});

  if (!write_configs.empty()) {
    for (const Candidate& candidate : candidates) {
      actseq::write_file_atomically(write_configs + "/" + candidate.config.name + ".json",
                                    actseq::predictor::format_model_config(candidate.config));
    }
    return 0;
  }
  std::cout << fmt::format("torch threads {}, mkldnn available {}, used {}, {} s per training measurement\n\n",
                           at::get_num_threads(), at::hasMKLDNN() ? "yes" : "no",
                           at::globalContext().userEnabledMkldnn() ? "yes" : "no", seconds);
  std::cout << "| candidate | batch | parameters | train samples/s | infer 50 ms (median) | p95 |\n";
  std::cout << "|:--|--:|--:|--:|--:|--:|\n";
  for (const Candidate& candidate : candidates) {
    const std::string label = fmt::format("{}-b{}", candidate.config.name, candidate.batch);
    if (!only.empty() && label.find(only) == std::string::npos) continue;
    torch::manual_seed(1);
    ActionNet net(candidate.config);
    const double rate = training_rate(net, candidate, seconds);
    const auto [median, p95] = inference_ms(net, candidate, seconds);
    std::cout << fmt::format("| {} | {} | {} | {:.0f} | {:.1f} | {:.1f} |\n", candidate.config.name, candidate.batch,
                             net->parameter_count(), rate, median, p95)
              << std::flush;
  }
  return 0;
}
