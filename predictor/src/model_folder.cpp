#include "actseq/predictor/model_folder.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <exception>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"
#include "actseq/core/strict_json.hpp"
#include "actseq/data/shard.hpp"

namespace actseq::predictor {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kLogColumns = 13;

// Epochs may be extended on resume; every other field must match the folder's config.
bool same_but_epochs(ModelConfig a, const ModelConfig& b) {
  a.training.epochs = b.training.epochs;
  return a == b;
}

constexpr std::string_view kHashPrefix = "fnv1a64:";
// The files model.json hashes, by the folder's format: the model's two files first (both required), then the optional
// calibration.
using HashedFiles = std::array<std::string_view, 3>;
constexpr HashedFiles kNetworkFiles = {"config.json", "weights.pt", "calibration.json"};
constexpr HashedFiles kTorchScriptFiles = {"torchscript.json", "torchscript.pt", "calibration.json"};
const HashedFiles& hashed_files(ModelFormat format) {
  return format == ModelFormat::torchscript ? kTorchScriptFiles : kNetworkFiles;
}

std::string content_hash(const fs::path& file) {
  return std::string(kHashPrefix) + data::to_hex(data::fnv1a64(read_file(file)));
}

bool well_formed_hash(const std::string& text) {
  if (!text.starts_with(kHashPrefix) || text.size() != kHashPrefix.size() + 16) return false;
  return std::all_of(text.begin() + static_cast<std::ptrdiff_t>(kHashPrefix.size()), text.end(),
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

// model.json as a JSON object; nullopt when there is none. InputError naming it when it is not one.
std::optional<nlohmann::json> read_record(const fs::path& record) {
  if (!fs::exists(record)) return std::nullopt;
  nlohmann::json root;
  try {
    root = parse_json_strict(read_file(record), record.string());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(record.string(), std::nullopt, fmt::format("not JSON: {}", e.what()));
  }
  if (!root.is_object()) throw InputError(record.string(), std::nullopt, "expected a JSON object");
  return root;
}

// model.json's "files": file name -> hash; empty when it records none. InputError for a malformed entry.
std::map<std::string, std::string> recorded_hashes(const nlohmann::json& record, const fs::path& source,
                                                   ModelFormat format) {
  const HashedFiles& names = hashed_files(format);
  std::map<std::string, std::string> hashes;
  const auto files = record.find("files");
  if (files == record.end()) return hashes;
  if (!files->is_object())
    throw InputError(source.string(), std::nullopt, "\"files\" must map file names to content hashes");
  for (const auto& [name, value] : files->items()) {
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw InputError(source.string(), std::nullopt,
                       fmt::format("\"files\" names {}, not a file of a model folder ({})", quote_for_message(name),
                                   fmt::join(names, ", ")));
    if (!value.is_string() || !well_formed_hash(value.get<std::string>()))
      throw InputError(source.string(), std::nullopt,
                       fmt::format("\"files\".{}: expected \"fnv1a64:\" and 16 hex digits", name));
    hashes[name] = value.get<std::string>();
  }
  for (const std::string_view required : {names[0], names[1]})
    if (hashes.count(std::string(required)) == 0)
      throw InputError(source.string(), std::nullopt, fmt::format("\"files\" has no hash of {}", required));
  return hashes;
}

// What a folder without hashes is told: how to take its files as they are.
std::string rehash_hint(const fs::path& root) {
  return fmt::format(
      "`actseq calibrate --model {} --data DATASET` takes its files as they are, fits a calibration "
      "and records them",
      root.string());
}

// An unsigned integer field of model.json, or `fallback` when absent.
std::size_t record_count(const nlohmann::json& record, const std::string& key, std::size_t fallback,
                         const fs::path& source) {
  const auto it = record.find(key);
  if (it == record.end()) return fallback;
  if (!it->is_number_unsigned())
    throw InputError(source.string(), std::nullopt, fmt::format("\"{}\": expected a non-negative integer", key));
  return it->get<std::size_t>();
}

std::vector<std::string> record_strings(const nlohmann::json& record, const std::string& key, const fs::path& source) {
  std::vector<std::string> values;
  const auto it = record.find(key);
  if (it == record.end()) return values;
  const auto malformed = [&] {
    return InputError(source.string(), std::nullopt, fmt::format("\"{}\": expected an array of strings", key));
  };
  if (!it->is_array()) throw malformed();
  for (const nlohmann::json& value : *it) {
    if (!value.is_string()) throw malformed();
    values.push_back(value.get<std::string>());
  }
  return values;
}

}  // namespace

std::string format_training_log(const std::vector<EpochRecord>& history) {
  std::string text =
      "epoch,learning_rate,train_loss,val_loss,val_mean_ap,ap_c,ap_tl,ap_tr,ap_ll,ap_lr,samples_per_s,"
      "data_wait_share,seconds\n";
  for (const EpochRecord& r : history) {
    text += fmt::format("{},{:.6g},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.1f},{:.4f},{:.1f}\n",
                        r.epoch, r.learning_rate, r.train_loss, r.val_loss, r.val_mean_ap, r.val_ap[0], r.val_ap[1],
                        r.val_ap[2], r.val_ap[3], r.val_ap[4], r.samples_per_s, r.data_wait_share, r.seconds);
  }
  return text;
}

std::vector<EpochRecord> parse_training_log(const std::string& text, const std::string& source, std::size_t max_rows) {
  std::vector<EpochRecord> history;
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);  // header
  long line_number = 1;
  while (history.size() < max_rows && std::getline(lines, line)) {
    ++line_number;
    std::istringstream fields(line);
    std::string field;
    std::vector<double> values;
    while (std::getline(fields, field, ',')) {
      try {
        values.push_back(std::stod(field));
      } catch (const std::exception&) {
        throw InputError(source, line_number, "not a number in the training log");
      }
    }
    if (values.size() != kLogColumns) throw InputError(source, line_number, "expected 13 columns in the training log");
    EpochRecord r;
    r.epoch = static_cast<std::size_t>(values[0]);
    r.learning_rate = values[1];
    r.train_loss = values[2];
    r.val_loss = values[3];
    r.val_mean_ap = values[4];
    for (std::size_t c = 0; c < data::action_count; ++c) r.val_ap[c] = values[5 + c];
    r.samples_per_s = values[10];
    r.data_wait_share = values[11];
    r.seconds = values[12];
    history.push_back(r);
  }
  return history;
}

ModelFormat ModelFolder::format() const {
  if (!fs::exists(torchscript_spec_file())) return ModelFormat::network;
  if (fs::exists(config_file()))
    throw InputError(root_.string(), std::nullopt,
                     "holds both config.json (actseq's network) and torchscript.json (a TorchScript model): one model "
                     "per folder");
  return ModelFormat::torchscript;
}

ModelConfig ModelFolder::open(FolderCheck check) const {
  if (format() == ModelFormat::torchscript)
    throw InputError(torchscript_spec_file().string(), std::nullopt,
                     "a TorchScript model folder: this needs actseq's own network (config.json + weights.pt)");
  if (!fs::exists(config_file())) read_config();  // the reader's message for a missing file
  if (!fs::is_regular_file(weights_file()))
    throw InputError(weights_file().string(), std::nullopt, "no weights: train the model first (actseq train)");
  check_files(check);  // before parsing: an edited config.json is named as edited, whatever it says
  return read_config();
}

TorchScriptSpec ModelFolder::open_torchscript(FolderCheck check) const {
  if (format() != ModelFormat::torchscript)
    throw InputError(torchscript_spec_file().string(), std::nullopt, "missing: not a TorchScript model folder");
  if (!fs::is_regular_file(torchscript_file()))
    throw InputError(torchscript_file().string(), std::nullopt,
                     "missing: a TorchScript model folder holds the model saved by torch.jit.save");
  check_files(check);  // before parsing, as open()
  return read_torchscript_spec(torchscript_spec_file());
}

void ModelFolder::check_files(FolderCheck check) const {
  const fs::path record_path = record_file();
  const std::optional<nlohmann::json> record = read_record(record_path);
  if (!record)
    throw InputError(record_path.string(), std::nullopt,
                     fmt::format("missing: it records the content hashes that make the folder's files one model; {}",
                                 rehash_hint(root_)));
  const HashedFiles& names = hashed_files(format());
  const std::map<std::string, std::string> hashes = recorded_hashes(*record, record_path, format());
  if (hashes.empty())
    throw InputError(record_path.string(), std::nullopt,
                     fmt::format("records no content hashes of {} and {} (a model from before they "
                                 "were recorded); {}",
                                 names[0], names[1], rehash_hint(root_)));
  for (const std::string_view name : names) {
    if (check == FolderCheck::model_files && name == "calibration.json") continue;
    const fs::path file = root_ / name;
    const auto recorded = hashes.find(std::string(name));
    if (recorded == hashes.end()) {
      if (fs::exists(file))
        throw InputError(file.string(), std::nullopt,
                         "not recorded in model.json (fitted for other weights, or by a calibrate that did not "
                         "finish): run actseq calibrate again, or remove it");
      continue;
    }
    if (!fs::is_regular_file(file))
      throw InputError(file.string(), std::nullopt, "missing, but model.json records it as part of the model");
    const std::string actual = content_hash(file);
    if (actual != recorded->second)
      throw InputError(file.string(), std::nullopt,
                       fmt::format("content hash {} is not the {} model.json records: the folder's files do not "
                                   "belong together (changed or copied in after they were saved)",
                                   actual, recorded->second));
  }
}

void ModelFolder::write_record(std::string_view facts) const {
  write_file_atomically(record_file(), record_text(facts, {}));
}

std::string ModelFolder::record_text(std::string_view facts, const std::map<std::string, fs::path>& staged) const {
  nlohmann::json record = nlohmann::json::parse(facts);
  if (!record.is_object()) throw InternalError("model folder: the training facts are not a JSON object");
  nlohmann::json files = nlohmann::json::object();
  const HashedFiles& names = hashed_files(format());
  for (const std::string_view name : names) {
    const auto replaced = staged.find(std::string(name));
    const fs::path file = replaced == staged.end() ? root_ / name : replaced->second;
    if (!file.empty() && fs::is_regular_file(file)) files[std::string(name)] = content_hash(file);
  }
  if (!files.contains(std::string(names[0])) || !files.contains(std::string(names[1])))
    throw InternalError(
        fmt::format("model folder {}: model.json written before {} and {}", root_.string(), names[0], names[1]));
  record["files"] = files;
  return record.dump(2) + "\n";
}

void ModelFolder::record_hashes() const {
  nlohmann::json record = read_record(record_file()).value_or(nlohmann::json::object());
  record.erase("files");
  write_record(record.dump());
}

bool ModelFolder::has_hashes() const {
  const std::optional<nlohmann::json> record = read_record(record_file());
  return record && !recorded_hashes(*record, record_file(), format()).empty();
}

bool ModelFolder::check_training_start(bool resume, const ModelConfig& config) const {
  if (fs::exists(torchscript_spec_file()))
    throw ConfigError(
        fmt::format("train: {} holds a TorchScript model (torchscript.json); choose another --out", root_.string()));
  if (!resume && fs::exists(config_file())) {
    throw ConfigError(
        fmt::format("train: {} already holds a model; --resume continues it, or choose another --out", root_.string()));
  }
  // A run killed before its first epoch ended left config.json and no checkpoint: --resume starts it over.
  const bool from_checkpoint = resume && fs::exists(checkpoint_file());
  if (resume && !from_checkpoint && !fs::exists(config_file())) {
    throw ConfigError(fmt::format("train --resume: {} has no checkpoint.pt to continue from", root_.string()));
  }
  // An edited config.json is refused as such (same_but_epochs would accept an edit that --config repeats).
  if (resume && fs::exists(config_file()) && has_hashes()) {
    const std::optional<nlohmann::json> record = read_record(record_file());
    const std::string recorded = recorded_hashes(*record, record_file(), ModelFormat::network).at("config.json");
    const std::string actual = content_hash(config_file());
    if (actual != recorded)
      throw InputError(config_file().string(), std::nullopt,
                       fmt::format("content hash {} is not the {} model.json records: edited after training started; "
                                   "--resume continues only the configuration it was trained with",
                                   actual, recorded));
  }
  if (resume && !same_but_epochs(read_config(), config)) {
    throw ConfigError(fmt::format(
        "train --resume: the configuration differs from the one {} was trained with (only training.epochs may "
        "change)",
        root_.string()));
  }
  return from_checkpoint;
}

void ModelFolder::check_resumed_run(const TrainingState& stored, const TrainingRun& run) const {
  if (stored.dataset_hash != run.dataset_hash) {
    throw ConfigError(fmt::format("train --resume: {} was trained on dataset {:016x}, {} is {:016x}", root_.string(),
                                  stored.dataset_hash, run.dataset.string(), run.dataset_hash));
  }
  if (stored.seed != run.seed) {
    throw ConfigError(
        fmt::format("train --resume: {} was trained with --seed {}, not {}", root_.string(), stored.seed, run.seed));
  }
  // Another training subset than model.json records would continue another experiment.
  const std::optional<nlohmann::json> stored_record = read_record(record_file());
  if (!stored_record) return;  // killed before the first epoch ended: nothing recorded yet
  const std::size_t every = record_count(*stored_record, "train_every", 1, record_file());
  const std::vector<std::string> exclude = record_strings(*stored_record, "exclude_maps", record_file());
  if (every != run.train_every || exclude != run.exclude_map_prefixes)
    throw ConfigError(fmt::format(
        "train --resume: {} was trained with --train-every {} and --exclude-maps '{}', not {} and '{}'", root_.string(),
        every, fmt::join(exclude, ","), run.train_every, fmt::join(run.exclude_map_prefixes, ",")));
  // Other labels learn another model; other thread counts sum in another order and give other weights.
  const bool truth = read_recorded_training().truth_labels;
  if (truth != run.truth_labels)
    throw ConfigError(fmt::format("train --resume: {} was trained with --labels {}, not {}", root_.string(),
                                  truth ? "sumo" : "auto", run.truth_labels ? "sumo" : "auto"));
  const std::size_t threads = record_count(*stored_record, "threads", run.threads, record_file());
  if (threads != run.threads)
    throw ConfigError(
        fmt::format("train --resume: {} was trained with --threads {}, not {} (the weights depend on "
                    "the thread count)",
                    root_.string(), threads, run.threads));
}

ModelConfig ModelFolder::read_config() const { return read_model_config(config_file()); }

RecordedTraining ModelFolder::read_recorded_training() const {
  RecordedTraining training;
  const std::optional<nlohmann::json> record = read_record(record_file());
  if (!record) return training;
  if (const auto labels = record->find("labels"); labels != record->end()) {
    if (!labels->is_string() || (*labels != "truth" && *labels != "automatic"))
      throw InputError(record_file().string(), std::nullopt, "\"labels\": expected \"automatic\" or \"truth\"");
    training.truth_labels = *labels == "truth";
  }
  training.exclude_map_prefixes = record_strings(*record, "exclude_maps", record_file());
  return training;
}

void ModelFolder::remove_calibration() const {
  std::error_code error;
  fs::remove(calibration_file(), error);
  if (error)
    throw IoError(fmt::format("{}: cannot remove the calibration of the previous weights: {}",
                              calibration_file().string(), error.message()));
}

void ModelFolder::write_config(const ModelConfig& config) const {
  write_file_atomically(config_file(), format_model_config(config));
}

std::vector<EpochRecord> ModelFolder::read_log(std::size_t epochs) const {
  if (!fs::exists(log_file())) return {};
  return parse_training_log(read_file(log_file()), log_file().string(), epochs);
}

void ModelFolder::write_log(const std::vector<EpochRecord>& history) const {
  write_file_atomically(log_file(), format_training_log(history));
}

}  // namespace actseq::predictor
