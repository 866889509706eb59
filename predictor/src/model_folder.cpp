#include "actseq/predictor/model_folder.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <exception>
#include <nlohmann/json.hpp>
#include <sstream>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"

namespace actseq::predictor {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kLogColumns = 13;

// Epochs may be extended on resume; every other field must match the folder's config.
bool same_but_epochs(ModelConfig a, const ModelConfig& b) {
  a.training.epochs = b.training.epochs;
  return a == b;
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

ModelConfig ModelFolder::open() const {
  ModelConfig config = read_config();
  if (!fs::is_regular_file(weights_file()))
    throw InputError(weights_file().string(), std::nullopt, "no weights: train the model first (actseq train)");
  return config;
}

bool ModelFolder::check_training_start(bool resume, const ModelConfig& config) const {
  if (!resume && fs::exists(config_file())) {
    throw ConfigError(
        fmt::format("train: {} already holds a model; --resume continues it, or choose another --out", root_.string()));
  }
  // A run killed before its first epoch ended left config.json and no checkpoint: --resume starts it over.
  const bool from_checkpoint = resume && fs::exists(checkpoint_file());
  if (resume && !from_checkpoint && !fs::exists(config_file())) {
    throw ConfigError(fmt::format("train --resume: {} has no checkpoint.pt to continue from", root_.string()));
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
  const fs::path record = record_file();
  if (!fs::exists(record)) return;  // killed before the first epoch ended: nothing recorded yet
  nlohmann::json stored_record;
  try {
    stored_record = nlohmann::json::parse(read_file(record));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(record.string(), std::nullopt, fmt::format("not JSON: {}", e.what()));
  }
  const std::size_t every = stored_record.value("train_every", std::size_t{1});
  const std::vector<std::string> exclude = stored_record.value("exclude_maps", std::vector<std::string>{});
  if (every != run.train_every || exclude != run.exclude_map_prefixes)
    throw ConfigError(fmt::format(
        "train --resume: {} was trained with --train-every {} and --exclude-maps '{}', not {} and '{}'", root_.string(),
        every, fmt::join(exclude, ","), run.train_every, fmt::join(run.exclude_map_prefixes, ",")));
}

ModelConfig ModelFolder::read_config() const { return read_model_config(config_file()); }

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
