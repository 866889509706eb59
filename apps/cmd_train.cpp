// actseq train / actseq predict: the action-sequence network trained on a dataset, and its predictions.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/training/data_parallel.hpp"
#include "actseq/training/train_model.hpp"
#include "calibration_lines.hpp"
#include "commands.hpp"
#include "option_ranges.hpp"
#include "predict_progress.hpp"

namespace actseq::cli {

namespace {

std::string clock_text(double seconds) {
  const long s = std::lround(seconds);
  return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
}

// One line, rewritten in place on a terminal, one line per report otherwise (a log file stays readable).
void print_progress(const training::TrainProgress& p) {
  const bool terminal = isatty(fileno(stderr)) != 0;
  if (p.validating) {
    fmt::print(stderr, "{}epoch {}/{}: {} samples, loss {:.4f}, {:.0f} samples/s; validating...\n",
               terminal ? "\r" : "", p.epoch, p.epochs, p.samples_done, p.loss, p.samples_per_s);
    return;
  }
  constexpr int kBar = 24;
  const double share =
      static_cast<double>(p.samples_done) / static_cast<double>(std::max<std::size_t>(p.epoch_samples, 1));
  const int filled = static_cast<int>(share * kBar);
  fmt::print(stderr, "{}epoch {}/{} [{}{}] {}/{} loss {:.4f} {:.0f} samples/s ETA {}{}", terminal ? "\r" : "", p.epoch,
             p.epochs, std::string(static_cast<std::size_t>(filled), '='),
             std::string(static_cast<std::size_t>(kBar - filled), ' '), p.samples_done, p.epoch_samples, p.loss,
             p.samples_per_s, clock_text(p.eta_s), terminal ? "" : "\n");
}

struct TrainCliOptions {
  std::string dataset;
  std::string config;
  std::string out;
  bool resume = false;
  std::uint64_t seed = 1;
  unsigned threads = 2;
  std::size_t epochs = 0;
  std::size_t epoch_samples = 0;
  double max_minutes = 0;
  std::string labels = "auto";
  std::size_t train_every = 1;
  std::vector<std::string> exclude_maps;
  training::LaunchOptions launch;  // data-parallel runs
  unsigned rank = 0;
  unsigned world_size = 0;  // 0: not given
  unsigned master_port = 0;
};

void run_train(const TrainCliOptions& cli) {
  training::TrainOptions options;
  options.dataset = cli.dataset;
  options.config = cli.config;
  options.out = cli.out;
  options.resume = cli.resume;
  options.seed = cli.seed;
  options.threads = cli.threads;
  if (cli.epochs > 0) options.epochs = cli.epochs;
  if (cli.epoch_samples > 0) options.epoch_samples = cli.epoch_samples;
  if (cli.max_minutes > 0) options.max_minutes = cli.max_minutes;
  options.labels = cli.labels == "sumo" ? predictor::LabelSource::truth : predictor::LabelSource::automatic;
  options.train_every = cli.train_every;
  options.exclude_map_prefixes = cli.exclude_maps;
  training::LaunchOptions launch = cli.launch;
  if (cli.world_size > 0) {  // --rank and --world-size come together (CLI11 checks it)
    launch.world_size = cli.world_size;
    launch.rank = cli.rank;
  }
  if (cli.master_port > 0) launch.master_port = static_cast<std::uint16_t>(cli.master_port);
  options.world = training::resolve_world(launch, training::process_environment());
  options.progress = print_progress;
  options.notice = print_model_note;
  options.epoch_finished = [](const training::EpochRecord& r) {
    fmt::print(
        "epoch {}: train loss {:.4f}, val loss {:.4f}, val mAP {:.3f} (c {:.3f} tl {:.3f} tr {:.3f} ll {:.3f} "
        "lr {:.3f}), {:.0f} samples/s, data wait {:.1f} %, {:.0f} s\n",
        r.epoch, r.train_loss, r.val_loss, r.val_mean_ap, r.val_ap[0], r.val_ap[1], r.val_ap[2], r.val_ap[3],
        r.val_ap[4], r.samples_per_s, 100 * r.data_wait_share, r.seconds);
    std::fflush(stdout);
  };
  const training::TrainResult result = training::train_model(options);
  if (options.world.rank > 0) {  // rank 0 reports the run and its folder
    fmt::print("rank {} of {}: trained {} epoch(s) in {}\n", options.world.rank, options.world.size, result.epochs_run,
               clock_text(result.train_seconds));
    return;
  }
  fmt::print("trained {} epoch(s) in {} into {} ({} epochs in the folder)\n", result.epochs_run,
             clock_text(result.train_seconds), cli.out, result.history.size());
  if (result.calibration) print_calibration(*result.calibration, cli.out);
}

struct PredictCliOptions {
  std::string model;
  std::string dataset;
  std::string split = "test";
  std::string out;
  unsigned threads = 2;
  bool no_calibration = false;
};

void run_predict(const PredictCliOptions& cli) {
  training::PredictOptions options;
  options.model = cli.model;
  options.dataset = cli.dataset;
  options.split = cli.split;
  options.out = cli.out;
  options.threads = cli.threads;
  options.calibration = cli.no_calibration ? predictor::CalibrationUse::off : predictor::CalibrationUse::apply;
  options.progress = predict_progress_printer();
  options.notice = print_model_note;
  const std::size_t count = training::predict_dataset(options);
  fmt::print("wrote {} ({} samples of split {}, 30 steps x 5 classes each)\n", cli.out, count, cli.split);
}

}  // namespace

void register_train_command(CLI::App& command) {
  auto train = std::make_shared<TrainCliOptions>();
  CLI::App* cmd = &command;
  cmd->add_option("--data", train->dataset, "Dataset folder (train and val splits)")->required();
  cmd->add_option("--config", train->config,
                  "Model and training configuration (configs/cpu.json, configs/paper.json); optional with --resume");
  cmd->add_option("--out", train->out, "Model folder to create (or to continue with --resume)")->required();
  cmd->add_flag("--resume", train->resume, "Continue the training in --out from its last checkpoint");
  cmd->add_option("--seed", train->seed, "Seed of initialisation, sampling, augmentation and dropout")
      ->check(seed_range())
      ->capture_default_str();
  cmd->add_option("--threads", train->threads, "LibTorch threads")->check(CLI::Range(1U, 256U))->capture_default_str();
  cmd->add_option("--epochs", train->epochs, "Override training.epochs")->check(CLI::Range(1, 10000));
  cmd->add_option("--epoch-samples", train->epoch_samples, "Override training.epoch_samples")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--max-minutes", train->max_minutes,
                  "Stop at the end of the first epoch that ends after this much time (a fixed budget)")
      ->check(CLI::Range(0.0, 100000.0));
  cmd->add_option("--labels", train->labels, "Labels to learn: auto (the labeler's) or sumo (simulator truth)")
      ->check(CLI::IsMember({"auto", "sumo"}))
      ->capture_default_str();
  cmd->add_option("--train-every", train->train_every,
                  "Train on every N-th sample of the train split only (subsampling by skipping, e.g. 20 = 5 %); the "
                  "epoch length and sample weights stay the same")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}))
      ->capture_default_str();
  cmd->add_option("--exclude-maps", train->exclude_maps,
                  "Leave out of training and validation the samples whose map key starts with this (repeatable), "
                  "e.g. irregular- to test on a scenario type never seen")
      ->delimiter(',');
  const std::string parallel = "Data-parallel (Gloo)";
  CLI::Option* world_size =
      cmd->add_option("--world-size", train->world_size,
                      "Processes training together, each started with its own --rank (same options otherwise); the "
                      "world size must divide training.batch_size and epoch_samples")
          ->check(CLI::Range(1U, 4096U))
          ->group(parallel);
  CLI::Option* rank =
      cmd->add_option("--rank", train->rank, "This process's rank, 0 .. world size - 1 (rank 0 writes --out)")
          ->check(CLI::Range(0U, 4095U))
          ->group(parallel);
  rank->needs(world_size);
  world_size->needs(rank);
  cmd->add_flag("--slurm", train->launch.slurm, "Rank and world size from SLURM_PROCID and SLURM_NTASKS (srun)")
      ->group(parallel);
  cmd->add_option("--rendezvous", train->launch.rendezvous,
                  "Where the ranks meet: tcp://HOST:PORT (rank 0's address) or file:///PATH (a fresh file on a "
                  "shared file system); default tcp:// from --master-addr")
      ->group(parallel);
  cmd->add_option("--master-addr", train->launch.master_addr, "Rank 0's host (default: MASTER_ADDR)")->group(parallel);
  cmd->add_option("--master-port", train->master_port, "Rank 0's port (default: MASTER_PORT, else 29500)")
      ->check(CLI::Range(1U, 65535U))
      ->group(parallel);
  cmd->add_option("--gloo-interface", train->launch.interface_name,
                  "Network interface for Gloo's traffic, e.g. ib0 (default: GLOO_SOCKET_IFNAME, else loopback for a "
                  "loopback rendezvous, else the host name's)")
      ->group(parallel);
  cmd->add_option("--rendezvous-timeout", train->launch.timeout_s,
                  "Seconds to wait for the other ranks, at the start and at each step")
      ->check(CLI::Range(1.0, 86400.0))
      ->capture_default_str()
      ->group(parallel);
  cmd->footer(
      "Example:\n  actseq train --data out/dataset-step6 --config configs/cpu.json --out out/models/cpu\n"
      "  actseq train --data out/dataset-step6 --out out/models/cpu --resume   # after a kill\n"
      "  actseq train ... --world-size 2 --rank 0 --master-addr 127.0.0.1 & actseq train ... --world-size 2 --rank 1 "
      "--master-addr 127.0.0.1\n"
      "  srun -n 4 actseq train ... --slurm   # with MASTER_ADDR set to the first node");
  cmd->callback([train] { run_train(*train); });
}

void register_predict_command(CLI::App& command) {
  auto predict = std::make_shared<PredictCliOptions>();
  CLI::App* pcmd = &command;
  pcmd->add_option("--model", predict->model,
                   "Model folder (config.json + weights.pt, or a TorchScript one: torchscript.json + torchscript.pt), "
                   "e.g. results/models/cpu")
      ->required();
  pcmd->add_option("--data", predict->dataset, "Dataset folder")->required();
  pcmd->add_option("--split", predict->split, "Split to predict")->capture_default_str();
  pcmd->add_option("--out", predict->out, "Predictions file to write (preds.bin)")->required();
  pcmd->add_option("--threads", predict->threads, "LibTorch threads")
      ->check(CLI::Range(1U, 256U))
      ->capture_default_str();
  pcmd->add_flag("--no-calibration", predict->no_calibration,
                 "The network's plain softmax, without the folder's calibration.json");
  pcmd->footer(
      "Example:\n  actseq predict --model results/models/cpu --data out/dataset-step6 --split test --out preds.bin");
  pcmd->callback([predict] { run_predict(*predict); });
}

}  // namespace actseq::cli
