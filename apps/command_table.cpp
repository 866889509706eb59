// The command table: every command of every actseq binary, in `actseq --help` order.
#define ACTSEQ_CLI_REF [[gnu::weak]]  // commands.hpp: null where a row's file is not linked
#include "command_table.hpp"

#include <array>
#include <string>

#include "built_binaries.hpp"
#include "commands.hpp"

namespace actseq::cli {

const BinaryInfo& binary_info(Binary binary) {
  static constexpr BinaryInfo kLight{"actseq", true, "", ""};
  static constexpr BinaryInfo kSim{"actseq-sim", kSimBinaryBuilt,
                                   "this actseq was built without the SUMO harness (ACTSEQ_WITH_SUMO=OFF)",
                                   "-DACTSEQ_WITH_SUMO=ON"};
  static constexpr BinaryInfo kTorch{"actseq-torch", kTorchBinaryBuilt,
                                     "this actseq was built without LibTorch (ACTSEQ_WITH_TORCH=OFF)",
                                     "-DACTSEQ_WITH_TORCH=ON"};
  static constexpr BinaryInfo kReplay{"actseq-replay", kReplayBinaryBuilt,
                                      "this actseq was built without SUMO or LibTorch (replay needs both)",
                                      "-DACTSEQ_WITH_SUMO=ON -DACTSEQ_WITH_TORCH=ON"};
  switch (binary) {
    case Binary::sim:
      return kSim;
    case Binary::torch:
      return kTorch;
    case Binary::replay:
      return kReplay;
    case Binary::light:
      break;
  }
  return kLight;
}

namespace {

constexpr std::string_view kDatasetDescription =
    "Inspect a dataset folder (samples of 5 s windows in shards, with maps, manifest and index)";
// eval with --model runs in actseq-torch: one text for both.
constexpr std::string_view kEvalDescription =
    "Score predictions of a dataset split: AP per class and mAP over every (sample, future step) pair (the "
    "paper's Table II), top-1/2/3 accuracy of the decoded ordered sequences overall and per sequence (Table III), "
    "confusion matrices, precision-recall curves and calibration. Writes OUT/metrics.json, OUT/report.md and the "
    "figures (PNG with CSV); OUT is replaced as a whole.";

// dataset build: one text for both binaries, but for the light one's --tracks and pointer to the SUMO build's own
// options.
constexpr std::string_view kDatasetBuildHead =
    "Build a dataset folder of labeled 5 s windows (samples in shards, maps, index, manifest).\n"
    "  --argoverse ROOT --maps MAPDIR: Argoverse 1 forecasting layout (ROOT/train/data/*.csv, val/data/*.csv;\n"
    "    test_obs is counted, not used: 2 s files have no future to label). Labels the focal AGENT (or every\n"
    "    track with --agents all) of each file; maps matched to CITY_NAME. Parallel over chunks of files.\n";
// The build from track CSV files is the light binary's only.
constexpr std::string_view kDatasetBuildTracks =
    "  --tracks CSV... --map MAP: track CSV files of any length in the Argoverse 1 columns (your own logs,\n"
    "    Argoverse 2 logs converted to CSV, `sim run` recordings) on one map file, or a folder of maps matched\n"
    "    to each CSV by name (the map's log id = the CSV's stem) or else by CITY_NAME; SUMO .net.xml, Argoverse\n"
    "    1 XML or Argoverse 2 JSON, detected from the content as `actseq label` does. Labels every track (the\n"
    "    AGENT only with --agents focal) every --stride steps. One unit per file; files in sorted order (2.csv\n"
    "    before 10.csv) are split by --split train,val,test files per cycle (8,1,1: files 0-7 train, 8 val,\n"
    "    9 test, 10-17 train, ...), or all go into one split with --one-split NAME. A malformed CSV row stops\n"
    "    the build naming file and line; fix it and rerun: the files already built are kept.\n";
constexpr std::string_view kDatasetBuildSumo =
    "  --sumo --scenario FILE... --samples N: simulates run r of every scenario with seed S + r (parallel\n"
    "    processes), splits by run (--split train,val,test runs per cycle), labels the noisy recordings per\n"
    "    vehicle every --stride steps, applies the mining rule and stores SUMO's truth labels beside the\n";
constexpr std::string_view kDatasetBuildTail =
    "Windows that are not labelable are counted by reason (`actseq dataset stats`). Deterministic: the same\n"
    "options give the same bytes for any --threads / --jobs; a killed build resumes where it stopped.\n"
    "Writes OUT/stats/ (Table I), OUT/build_report.json (time, peak memory, load) and, for SUMO, OUT/mining.md.";

}  // namespace

// Built on first use, not at start-up: no other file's static initialisation can see it half made.
std::span<const CommandRow> command_table() {
  static const std::string dataset_build_light_description =
      std::string(kDatasetBuildHead) + std::string(kDatasetBuildTracks) + std::string(kDatasetBuildSumo) +
      "    labeler's; stops at the first cycle end with N train samples. Run by actseq-sim (ACTSEQ_WITH_SUMO=ON):\n"
      "    `actseq dataset build --sumo --help` lists its options.\n" +
      std::string(kDatasetBuildTail);
  static const std::string dataset_build_sumo_description =
      std::string(kDatasetBuildHead) + std::string(kDatasetBuildSumo) +
      "    labeler's; stops at the first cycle end with N train samples.\n" + std::string(kDatasetBuildTail);

  static const auto commands = std::to_array<CommandRow>({
      {"map", "", "", Binary::light,
       "Inspect and draw lane-graph maps: SUMO .net.xml, Argoverse 1 XML,\n"
       "Argoverse 2 JSON (the format is detected from the content)",
       register_map_commands},
      {"tracks", "", "", Binary::light, "Inspect trajectory files (Argoverse 1 forecasting CSV)",
       register_tracks_commands},
      {"dataset", "", "", Binary::light, kDatasetDescription, register_dataset_commands},
      // actseq-sim has the group too: dataset build --sumo joins it.
      {"dataset", "", "", Binary::sim, kDatasetDescription, register_dataset_commands},
      {"raster", "", "", Binary::light,
       "Draw one dataset sample as the predictor's input: 5 frames (t = -1.9 .. 0 s) x 7 layers (lanes, target, "
       "target vx/vy, others, others vx/vy), centred on the target at t0 and turned to its heading, as a labelled "
       "PNG grid (velocity layers in a diverging colour map).",
       register_raster_command},
      {"label", "", "", Binary::light,
       "Label tracks with per-step actions: cruise (c), turn left/right (tl/tr), lane change left/right (ll/lr).\n"
       "Pipeline (paper sec. III): RTS smoothing (constant acceleration) -> lane assignment (HMM over lanes within\n"
       "5 m, Viterbi) -> action extraction (turns from the lanes' turn direction, lane changes from neighbour\n"
       "transitions, their extent fitted to the lateral motion). A track whose lane path needs an unconnected\n"
       "transition, uses a u-turn lane, leaves the map, or is too short is not labelable: it gets no actions and\n"
       "a reason, never a guess. A track that leaves the map's edge (an Argoverse log map is a crop) only at its\n"
       "start or end can have its part on the map labelled instead: parameter track.label_on_map_part = true (the cut\n"
       "steps get no lane and no action; the summary's map_cut and the output say where the cut is).",
       register_label_command},
      {"sim", "", "", Binary::sim, "SUMO simulation: recordings with known ground-truth actions",
       register_sim_commands},
      {"sim", "check-labeler", "", Binary::sim,
       "Measure the labeler against SUMO ground truth.\n"
       "Simulates the scenario once per seed (parallel processes, noise-free), adds driver behaviour SUMO lacks\n"
       "(in-lane wander, corner cutting, tracks cut anywhere; --no-driver-behaviour), then for each noise level adds\n"
       "detector-like noise (white sigma, drifting bias scaled with it, 2% dropped samples; level 0 = clean),\n"
       "labels whole tracks and every 5 s window on its own (as Argoverse forces) and compares step by step.\n"
       "A truth-labelable window the labeler rejects counts as an error. Simulations are reused on a rerun.\n"
       "Example: actseq sim check-labeler --scenario scenarios/arterial.json --seeds 1,2,3 --out out/check",
       register_check_labeler_command},
      {"dataset", "build", "", Binary::light, dataset_build_light_description, register_dataset_build_command},
      {"dataset", "build", "--sumo", Binary::sim, dataset_build_sumo_description, register_dataset_build_sumo_command},
      {"sim", "export-argoverse", "", Binary::sim,
       "Write a SUMO world in Argoverse 1 forecasting layout: ROOT/{train,val}/data/<n>.csv (5 s windows of noisy\n"
       "recordings, one AGENT each, an AV and OTHERS within --radius), ROOT/test_obs/data (2 s files),\n"
       "ROOT/<split>/agent_truth.csv (SUMO's actions of each AGENT), ROOT/map_files/ (each run's network as\n"
       "Argoverse 1 XML; one city per run) and ROOT/export.json. Seeds of different splits are different runs.",
       register_export_argoverse_command},
      {"eval", "", "", Binary::light, kEvalDescription, register_eval_command},
      {"baseline", "", "", Binary::light,
       "Run a baseline (k-NN or random, fitted on a training split; or the map heuristic) and write its predictions "
       "of a dataset split as a predictions file, for actseq eval --predictions.",
       register_baseline_command},
      {"train", "", "", Binary::torch,
       "Train the action-sequence network on a dataset: Adam, step decay (the config's learning rate, halved every "
       "lr_halve_every epochs), a fixed number of samples per epoch drawn by the paper's weighted sampling (x3 with a "
       "turn, x10 with a lane change in the horizon), per-step cross entropy, validation mAP after every epoch. Each "
       "epoch ends with checkpoint.pt, weights.pt, log.csv, curves.png and model.json written atomically; --resume "
       "continues a killed run with the same result. At the end, calibration.json is fitted on the validation split "
       "(actseq calibrate).",
       register_train_command},
      {"predict", "", "", Binary::torch,
       "Per-step action probabilities (30 steps x 5 classes) of every sample of a dataset split from a trained model, "
       "into a predictions file (predictor/predictions.hpp documents the format; actseq eval reads it).",
       register_predict_command},
      {"calibrate", "", "", Binary::torch,
       "Fit the calibration of a trained model's probabilities on a dataset split (default val): one temperature and "
       "a logit bias per class, p = softmax(z / T + b) per future step, by minimising the negative log-likelihood "
       "(Newton, deterministic). Writes MODEL/calibration.json and rewrites MODEL/model.json with the content hashes "
       "of config.json, weights.pt and calibration.json; predict, eval --model and replay apply it unless "
       "--no-calibration. actseq train fits one on its validation split at its end.",
       register_calibrate_command},
      {"eval", "", "--model", Binary::torch, kEvalDescription, register_eval_model_command},
      {"replay", "", "", Binary::replay,
       "Closed-loop replay: step a SUMO scenario while the network predicts, online, the next 3 s of actions of the "
       "vehicles around an ego from the noisy recording so far; score the predictions against the SUMO truth and the "
       "labeler afterwards (mAP, top-N, by lead time, anticipation of maneuvers) and render a video.",
       register_replay_command},
  });
  return commands;
}

bool is_handed_over(const CommandRow& row) {
  if (row.binary == Binary::light) return false;
  if (!row.selector.empty()) return true;
  for (const CommandRow& light : command_table())
    if (light.binary == Binary::light && light.group == row.group && light.subcommand == row.subcommand) return false;
  return true;
}

}  // namespace actseq::cli
