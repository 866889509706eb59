// A trained model's folder: its files named once, the checks before a training run writes into it or an inference
// reads it, the content hashes that make its files one model, and the training log's codec. No LibTorch here (the
// weights' codec is model_files.hpp); part of actseq::predictor_torch, which owns the network's whole life
// (DESIGN.md "Layout").
//
// A model folder:
//   config.json       the ModelConfig it was trained with (read back by predict, eval, replay and by --resume)
//   weights.pt        the weights after the last finished epoch, a state dict Python's torch.load reads
//   calibration.json  the calibration of its probabilities (calibration.hpp), fitted on the validation split at the
//                     end of `actseq train` or by `actseq calibrate`; optional
//   checkpoint.pt     weights + Adam state + epoch + random state: what --resume continues from
//   log.csv           one row per epoch (EpochRecord): losses, validation mAP and APs, learning rate, speed
//   curves.png        the learning curves (loss and validation mAP per epoch)
//   model.json        the dataset's content hash and path, seed, subset, epochs done, training time, last mAP, and
//                     "files": the content hashes of config.json, weights.pt and calibration.json
// A training run writes every file atomically at the end of each epoch, so a killed run loses at most the epoch in
// progress, and --resume continues it with the same weights an uninterrupted run would have reached.
//
// One model, one set of files. model.json's "files" maps config.json, weights.pt and (when there is one)
// calibration.json to "fnv1a64:<16 hex digits>" of their bytes (FNV-1a 64, as the dataset's content hash: it finds
// edits and mix-ups, it is no signature). A writer writes the files first and model.json last, each atomically, so
// model.json names a set that was complete (an epoch removes the previous weights' calibration.json before it
// writes new weights). Every reader of a model (predict, eval --model, replay, calibrate) checks the set before it
// uses any of it and refuses with an InputError (exit 3) naming the file: one whose hash differs, a recorded file
// that is missing, a calibration.json model.json does not record, a model.json that is not JSON or has malformed
// fields. A folder whose model.json records no hashes (or that has none: made before hashes, or by hand) is refused
// too, with the way out: `actseq calibrate --model M --data DS` takes the files as they are, fits a calibration and
// records all three. --resume checks config.json's hash (the weights it continues are checkpoint.pt's; a kill
// between weights.pt and model.json is what it repairs); a folder from before hashes resumes and is hashed at its
// next epoch.
//
// A TorchScript model folder (a foreign model, DESIGN.md "Predictor") holds, instead of config.json and weights.pt:
//   torchscript.json  the raster the model reads and what it outputs (torchscript_spec.hpp)
//   torchscript.pt    the model, saved by torch.jit.save (Python) or torch::jit::Module::save
// plus optionally calibration.json, and model.json recording the hashes of those files: the same rule as above, with
// torchscript.json and torchscript.pt in the places of config.json and weights.pt. Predict, eval --model, replay and
// calibrate read either kind; scripts/export_torchscript.py writes one (from actseq's own network or any module).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/predictor/model_config.hpp"
#include "actseq/predictor/torchscript_spec.hpp"

namespace actseq::predictor {

// One finished epoch of a training run: a row of log.csv.
struct EpochRecord {
  std::size_t epoch = 0;  // 1-based
  double learning_rate = 0;
  double train_loss = 0;  // mean per-step cross entropy over the epoch
  double val_loss = 0;
  double val_mean_ap = 0;
  std::array<double, data::action_count> val_ap{};  // c, tl, tr, ll, lr (0 for a class absent from the labels)
  double samples_per_s = 0;                         // training samples per wall second, data waits included
  double data_wait_share = 0;  // share of the epoch's training time spent waiting for rendered batches
  double seconds = 0;          // wall time of the epoch, validation included
};

// log.csv: a header and one row per record, fixed precision per column.
std::string format_training_log(const std::vector<EpochRecord>& history);
// The first `max_rows` rows of a log (the epochs a checkpoint has); `source` names the file in errors: InputError
// with the line for a field that is not a number or a row without 13 columns.
std::vector<EpochRecord> parse_training_log(const std::string& text, const std::string& source, std::size_t max_rows);

// What checkpoint.pt records beside the weights and the optimizer (model_files.hpp).
struct TrainingState {
  std::uint64_t epochs_done = 0;  // the next epoch to run is epochs_done (0-based)
  std::uint64_t seed = 0;
  std::uint64_t dataset_hash = 0;
};

// What model.json says of the training run that a calibration must follow: the labels it learnt and the maps it
// left out (their samples are not the model's validation data either).
struct RecordedTraining {
  bool truth_labels = false;  // "labels": "truth" (SUMO's) rather than "automatic"
  std::vector<std::string> exclude_map_prefixes;
};

// What a resumed run must share with the run that made the folder.
struct TrainingRun {
  std::filesystem::path dataset;  // for messages
  std::uint64_t dataset_hash = 0;
  std::uint64_t seed = 0;
  std::size_t train_every = 1;  // the training subset (TrainOptions), recorded in model.json
  std::vector<std::string> exclude_map_prefixes;
  bool truth_labels = false;  // --labels sumo: recorded as "labels" (RecordedTraining)
  unsigned threads = 0;       // LibTorch threads: the weights depend on them (sums in another order)
};

// What open() and check_files() hold to model.json's hashes: every file, or config.json and weights.pt only
// (actseq calibrate, which replaces calibration.json and so neither reads nor checks the old one).
enum class FolderCheck : std::uint8_t { every_file, model_files };

// Which kind of model a folder holds: actseq's own network (config.json + weights.pt) or a TorchScript model
// (torchscript.json + torchscript.pt).
enum class ModelFormat : std::uint8_t { network, torchscript };

class ModelFolder {
 public:
  explicit ModelFolder(std::filesystem::path root) : root_(std::move(root)) {}

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path config_file() const { return root_ / "config.json"; }
  std::filesystem::path weights_file() const { return root_ / "weights.pt"; }
  std::filesystem::path checkpoint_file() const { return root_ / "checkpoint.pt"; }
  std::filesystem::path log_file() const { return root_ / "log.csv"; }
  std::filesystem::path curves_file() const { return root_ / "curves.png"; }
  std::filesystem::path record_file() const { return root_ / "model.json"; }
  std::filesystem::path calibration_file() const { return root_ / "calibration.json"; }
  std::filesystem::path torchscript_spec_file() const { return root_ / "torchscript.json"; }
  std::filesystem::path torchscript_file() const { return root_ / "torchscript.pt"; }

  // torchscript when the folder has torchscript.json, else network (whose readers name a missing config.json).
  // InputError naming the folder when it has both config.json and torchscript.json.
  ModelFormat format() const;

  // A trained model, for inference (predict, eval --model, replay, calibrate): its configuration, after checking
  // that the weights are there and that model.json's hashes match (check_files). InputError naming the file when
  // config.json is missing or damaged, weights.pt is missing, or a file is not the one model.json records.
  // A TorchScript folder is refused here, naming its torchscript.json (open_torchscript reads it).
  ModelConfig open(FolderCheck check = FolderCheck::every_file) const;
  // A TorchScript model, for inference: its torchscript.json, after the same checks (torchscript.pt there, the hashes
  // model.json records). InputError naming the file that is missing, damaged or not the recorded one.
  TorchScriptSpec open_torchscript(FolderCheck check = FolderCheck::every_file) const;

  // The rule of the header: every recorded file is there with its recorded hash, calibration.json is recorded when
  // it exists, and model.json is a JSON object with a well-formed "files". InputError naming the first bad file.
  void check_files(FolderCheck check = FolderCheck::every_file) const;
  // model.json: the fields of `facts` (a JSON object's text: what a training run records) with "files" set to the
  // hashes of the folder's files as they are now; written atomically, after the files it names.
  void write_record(std::string_view facts) const;
  // The text write_record would write, with the hashes of the files as a file-set commit (core/file_set.hpp) will
  // leave them: `staged` maps a file name to the temporary that becomes it, or to an empty path for one it removes.
  std::string record_text(std::string_view facts, const std::map<std::string, std::filesystem::path>& staged) const;
  // model.json rewritten with the hashes of the files as they are now, its other fields kept (a folder without a
  // model.json gets one with "files" only): after calibrate wrote calibration.json, and how a folder from before
  // hashes is taken as it is. InputError for a model.json that is not a JSON object.
  void record_hashes() const;
  // Whether model.json records hashes (false without a model.json); InputError when it is malformed.
  bool has_hashes() const;
  // model.json's labels and excluded maps (the defaults without a model.json or the keys); InputError naming it for
  // a malformed one.
  RecordedTraining read_recorded_training() const;

  // Before a training run writes into the folder (the caller holds no lock yet). ConfigError when the folder holds a
  // TorchScript model, when a fresh run (`resume` false) would overwrite a model (a config.json); with `resume`, when
  // there is neither checkpoint.pt nor config.json, or when `config` differs from config.json's in more than
  // training.epochs; with `resume`, InputError when model.json records hashes and config.json's differs (an edited
  // config). Returns whether the run continues checkpoint.pt (false: a fresh run, or one killed before its first epoch
  // ended, which starts over).
  bool check_training_start(bool resume, const ModelConfig& config) const;
  // After --resume loaded checkpoint.pt (`stored`): ConfigError when its dataset or seed, or model.json's training
  // subset, are not `run`'s; InputError naming model.json when it is malformed.
  void check_resumed_run(const TrainingState& stored, const TrainingRun& run) const;

  ModelConfig read_config() const;  // config.json (InputError / ConfigError naming it)
  // Removes calibration.json (it belongs to weights about to be replaced); nothing when there is none.
  void remove_calibration() const;
  void write_config(const ModelConfig& config) const;
  // The first `epochs` rows of log.csv; none when there is no log yet.
  std::vector<EpochRecord> read_log(std::size_t epochs) const;
  void write_log(const std::vector<EpochRecord>& history) const;

 private:
  std::filesystem::path root_;
};

}  // namespace actseq::predictor
