#include "actseq/pipeline/prediction_eval.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <unordered_map>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/core/message.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/core/staged_outputs.hpp"
#include "actseq/eval/prediction_report.hpp"
#include "actseq/predictor/baselines.hpp"
#include "actseq/predictor/map_heuristic.hpp"
#include "actseq/predictor/ordered_sequences.hpp"
#include "actseq/render/metric_charts.hpp"

namespace actseq::pipeline {

namespace {

std::string_view truth_name(EvalTruth truth) { return truth == EvalTruth::sumo ? "sumo" : "auto"; }

nlohmann::json optional_number(std::optional<double> v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json top_n(const eval::TopNCounts& c) {
  return {{"count", c.count}, {"top1", c.accuracy(1)}, {"top2", c.accuracy(2)}, {"top3", c.accuracy(3)}};
}

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

void BaselineSpec::validate() const {
  if (kind == Kind::map && !train_dataset.empty())
    throw ConfigError("--baseline map learns nothing: it takes no --train");
  if (kind != Kind::map && train_dataset.empty())
    throw ConfigError(fmt::format("--baseline {} needs --train DS (the dataset it is fitted on)",
                                  kind == Kind::random ? "random" : "knn"));
  if (k && kind != Kind::knn) throw ConfigError("--k is for --baseline knn");
  if (kind == Kind::knn) predictor::KnnParams{k.value_or(kDefaultK)}.validate();
  if (kind != Kind::map && !data::valid_split_name(train_split))
    throw ConfigError(fmt::format("baseline: {} is not a split name", quote_for_message(train_split)));
}

predictor::Predictions run_baseline(const BaselineSpec& spec, const data::DatasetReader& reader,
                                    const std::string& split, unsigned threads) {
  spec.validate();
  if (spec.kind == BaselineSpec::Kind::map)
    return predictor::predict_split(predictor::MapHeuristicBaseline(reader), reader, split, threads);
  const data::DatasetReader train(spec.train_dataset);
  if (train.manifest().build.window.future_steps != reader.manifest().build.window.future_steps)
    throw ConfigError(fmt::format("baseline: the training dataset {} has {} future steps, {} has {}",
                                  spec.train_dataset.string(), train.manifest().build.window.future_steps,
                                  reader.root().string(), reader.manifest().build.window.future_steps));
  if (spec.kind == BaselineSpec::Kind::random)
    return predictor::predict_split(predictor::RandomBaseline::fit(train, spec.train_split), reader, split, threads);
  const predictor::KnnBaseline knn =
      predictor::KnnBaseline::fit(train, spec.train_split, {spec.k.value_or(BaselineSpec::kDefaultK)});
  return predictor::predict_split(knn, reader, split, threads);
}

std::map<std::string, eval::ActionSequence> read_ordered_truth(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  std::map<std::string, eval::ActionSequence> out;
  std::size_t start = 0;
  for (long line = 1; start < text.size(); ++line) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string_view row = trim(std::string_view(text).substr(start, end - start));
    start = end + 1;
    if (row.empty()) continue;
    const auto fail = [&](const std::string& what) { return InputError(path.string(), line, what); };
    // The id may hold anything but a line break; the sequence never holds a comma: split at the last one.
    const std::size_t comma = row.rfind(',');
    if (comma == std::string_view::npos) throw fail("expected SAMPLE_ID,ORDERED (no comma)");
    const std::string id(trim(row.substr(0, comma)));
    const std::string_view ordered = trim(row.substr(comma + 1));
    if (line == 1 && lowercase(id) == "sample_id" && lowercase(ordered) == "ordered") continue;
    if (id.empty()) throw fail("empty sample id");
    eval::ActionSequence sequence;
    std::size_t from = 0;
    while (from <= ordered.size()) {
      const std::size_t semicolon = std::min(ordered.find(';', from), ordered.size());
      const std::string_view code = trim(ordered.substr(from, semicolon - from));
      const auto action = data::parse_action(code);
      if (!action)
        throw fail(fmt::format("sample {}: {} is not an action (c, tl, tr, ll, lr; separated by ';')",
                               quote_for_message(id), quote_for_message(code)));
      if (!sequence.empty() && sequence.back() == *action)
        throw fail(fmt::format("sample {}: {} follows itself (an ordered sequence lists each maneuver once)",
                               quote_for_message(id), quote_for_message(code)));
      sequence.push_back(*action);
      from = semicolon + 1;
    }
    if (!out.emplace(id, std::move(sequence)).second)
      throw fail(fmt::format("sample {} is given twice", quote_for_message(id)));
  }
  if (out.empty())  // else top-N would be scored on no sample and read 0 %
    throw InputError(path.string(), std::nullopt, "no sample: list at least one SAMPLE_ID,ORDERED line");
  return out;
}

void PredictionEvalOptions::validate() const {
  if (!data::valid_split_name(split))
    throw ConfigError(fmt::format("{} is not a split name", quote_for_message(split)));
  validate_thread_count(threads, "--threads");
  if (sequence_actions != predictor::kPaperSequenceActions && sequence_actions != predictor::kMaxSequenceActions)
    throw ConfigError(
        fmt::format("--sequence-actions {}: the decoder proposes sequences of at most 2 (the paper) or 3 "
                    "actions",
                    sequence_actions));
  if (bootstrap == 1) throw ConfigError("--bootstrap 1: one resample gives no spread (0 = off, or at least 2)");
  if (bootstrap > kMaxBootstrapResamples)
    throw ConfigError(fmt::format("--bootstrap {}: at most {} resamples", bootstrap, kMaxBootstrapResamples));
}

PredictionEvalResult evaluate_predictions(const data::DatasetReader& reader, const predictor::Predictions& predictions,
                                          const PredictionEvalOptions& options) {
  options.validate();
  const std::string& split = options.split;
  const std::string dataset = reader.root().string();
  const std::size_t n = reader.size(split);
  const std::size_t steps = reader.manifest().build.window.future_steps;
  const predictor::PredictionsHeader& header = predictions.header;
  if (header.dataset_content_hash != reader.manifest().content_hash)
    throw ConfigError(fmt::format("the predictions ({}) are of dataset {}, {} is {}: predict on this dataset again",
                                  header.source, data::to_hex(header.dataset_content_hash), dataset,
                                  data::to_hex(reader.manifest().content_hash)));
  if (header.split != split)
    throw ConfigError(
        fmt::format("the predictions ({}) are of split '{}', not '{}'", header.source, header.split, split));
  if (header.steps != steps)
    throw ConfigError(fmt::format("the predictions have {} steps, the dataset {}", header.steps, steps));
  // Positions strictly increase (the file guarantees it): n of them ending at n - 1 are exactly 0 .. n - 1.
  if (predictions.size() != n || (n > 0 && predictions.positions.back() != n - 1))
    throw ConfigError(
        fmt::format("the predictions cover {} samples of split '{}', which has {}: every sample needs one",
                    predictions.size(), split, n));

  std::optional<std::map<std::string, eval::ActionSequence>> hand;
  if (options.ordered_truth) hand = read_ordered_truth(*options.ordered_truth);

  std::vector<data::Action> truth;
  truth.reserve(n * steps);
  std::vector<eval::ActionSequence> truth_sequences;
  std::vector<std::size_t> scored_positions;  // samples whose ordered sequence is scored
  std::vector<std::size_t> kept_positions;    // samples of the map prefix (every sample without one)
  std::vector<std::string> scored_ids;
  std::unordered_map<std::string, std::size_t> found;
  std::vector<std::uint32_t> vehicle_of_kept;  // dense ids of "scene/target" (the bootstrap's groups)
  std::unordered_map<std::string, std::uint32_t> vehicle_ids;
  std::vector<std::size_t> kept_index_of_scored;
  std::size_t position = 0;
  reader.for_each(split, [&](const data::Sample& s) {
    if (!options.map_prefix.empty() && !s.map_key.starts_with(options.map_prefix)) {
      ++position;
      return;
    }
    kept_positions.push_back(position);
    const auto vehicle = vehicle_ids.try_emplace(s.scene + "/" + s.target_id, vehicle_ids.size()).first;
    vehicle_of_kept.push_back(vehicle->second);
    if (options.truth == EvalTruth::sumo && !s.truth_labels)
      throw ConfigError(
          position == 0 ? fmt::format("--truth sumo: dataset {} has no SUMO truth labels (its first "
                                      "sample in '{}', {}, has none)",
                                      dataset, split, data::sample_id(s))
                        : fmt::format("--truth sumo: sample {} of {} has no SUMO truth", data::sample_id(s), dataset));
    const std::vector<data::Action>& labels = options.truth == EvalTruth::sumo ? *s.truth_labels : s.future_labels;
    truth.insert(truth.end(), labels.begin(), labels.end());
    if (!hand) {
      truth_sequences.push_back(data::ordered_sequence(labels));
      scored_positions.push_back(position);
      scored_ids.push_back(data::sample_id(s));
      kept_index_of_scored.push_back(kept_positions.size() - 1);
    } else if (const auto it = hand->find(data::sample_id(s)); it != hand->end()) {
      truth_sequences.push_back(it->second);
      scored_positions.push_back(position);
      scored_ids.push_back(it->first);
      kept_index_of_scored.push_back(kept_positions.size() - 1);
      found.emplace(it->first, position);
    }
    ++position;
  });
  if (hand && found.size() != hand->size()) {
    for (const auto& [id, sequence] : *hand)
      if (!found.contains(id))
        throw InputError(options.ordered_truth->string(), std::nullopt,
                         fmt::format("sample {} is not in split '{}' of {}", quote_for_message(id), split, dataset));
  }

  if (kept_positions.empty())
    throw ConfigError(fmt::format("--maps {}: no sample of split '{}' of {} has a map key starting with it",
                                  quote_for_message(options.map_prefix), split, dataset));

  PredictionEvalResult out;
  out.source = header.source;
  out.samples = kept_positions.size();
  out.sequences_scored = scored_positions.size();
  std::vector<float> kept_rows;  // the kept samples' rows, in order, beside their truth (when not all are kept)
  if (kept_positions.size() != n) {
    kept_rows.reserve(kept_positions.size() * steps * data::action_count);
    for (std::size_t p : kept_positions) {
      const auto row = predictions.row(p);
      kept_rows.insert(kept_rows.end(), row.begin(), row.end());
    }
  }
  const eval::ProbabilityRows rows{kept_positions.size() == n ? std::span<const float>(predictions.probabilities)
                                                              : std::span<const float>(kept_rows),
                                   steps};
  out.steps = eval::score_steps(rows, truth);
  const auto decode = [&](std::size_t max_actions) {
    return parallel_transform<std::vector<eval::ActionSequence>>(
        scored_positions.size(), options.threads, [&](std::size_t i) {
          std::vector<eval::ActionSequence> sequences;
          for (predictor::ScoredSequence& s :
               predictor::most_likely_sequences(predictions.row(scored_positions[i]), eval::kTopRanks, max_actions))
            sequences.push_back(std::move(s.actions));
          return sequences;
        });
  };
  const auto ranked = decode(predictor::kPaperSequenceActions);
  out.sequences = eval::score_sequences(truth_sequences, ranked);
  if (options.sequence_actions == predictor::kMaxSequenceActions)
    out.sequences_three_actions = eval::score_sequences(truth_sequences, decode(predictor::kMaxSequenceActions));
  if (options.bootstrap > 0) {
    std::vector<eval::SequenceOutcomeFlags> flags(kept_positions.size());
    for (std::size_t i = 0; i < scored_positions.size(); ++i)
      flags[kept_index_of_scored[i]] = {true, !ranked[i].empty() && ranked[i].front() == truth_sequences[i],
                                        truth_sequences[i] != eval::ActionSequence{data::Action::cruise}};
    out.spread = eval::bootstrap_by_group(rows, truth, vehicle_of_kept, flags,
                                          {options.bootstrap, options.bootstrap_seed, 0.95});
  }
  out.outcomes.reserve(scored_positions.size());
  for (std::size_t i = 0; i < scored_positions.size(); ++i)
    out.outcomes.push_back({scored_positions[i], std::move(scored_ids[i]), truth_sequences[i], ranked[i]});
  return out;
}

namespace {

// A CSV field in double quotes, inner quotes doubled (RFC 4180): ids come from the input files.
std::string csv_quoted(std::string_view field) {
  std::string text = "\"";
  for (const char c : field) text += c == '"' ? std::string("\"\"") : std::string(1, c);
  return text + "\"";
}

std::string samples_csv(const std::vector<SampleOutcome>& outcomes) {
  std::string text = "position,sample_id,truth,top1,top2,top3,hit_rank\n";
  for (const SampleOutcome& o : outcomes) {
    std::size_t hit = 0;
    std::array<std::string, eval::kTopRanks> names;
    for (std::size_t r = 0; r < o.ranked.size() && r < names.size(); ++r) {
      names[r] = data::format_sequence(o.ranked[r]);
      if (hit == 0 && o.ranked[r] == o.truth) hit = r + 1;
    }
    text += fmt::format("{},{},\"{}\",\"{}\",\"{}\",\"{}\",{}\n", o.position, csv_quoted(o.id),
                        data::format_sequence(o.truth), names[0], names[1], names[2], hit);
  }
  return text;
}

// eval's figure data as render draws it (render does not know eval's types).
std::vector<render::ActionCurve> drawn(std::vector<eval::ClassCurve> curves) {
  std::vector<render::ActionCurve> out;
  out.reserve(curves.size());
  for (eval::ClassCurve& c : curves) out.push_back({c.action, std::move(c.legend), std::move(c.x), std::move(c.y)});
  return out;
}

void save_sequence_confusion(const eval::SequenceConfusion& matrix, std::string title, const std::filesystem::path& csv,
                             const std::filesystem::path& png) {
  eval::write_sequence_confusion_csv(matrix, csv);
  eval::ShownSequenceConfusion shown = eval::shown_sequence_confusion(matrix);
  render::save_sequence_confusion_png(
      {std::move(title), std::move(shown.labels), std::move(shown.row_shares), shown.ranks, shown.min_truth_samples},
      png);
}

// The headline numbers with their percentile intervals over resampled vehicles.
std::string spread_markdown(const PredictionEvalResult& result, const eval::BootstrapSpread& spread) {
  const auto cell = [](std::optional<double> value, const std::optional<eval::Interval>& interval) {
    if (!value || !interval) return std::string("-");
    return fmt::format("{:.1f} [{:.1f}, {:.1f}]", 100 * *value, 100 * interval->low, 100 * interval->high);
  };
  std::string text = fmt::format(
      "## Spread over vehicles ({} bootstrap resamples of {} vehicles, {:.0f} % percentile intervals), in %\n\n"
      "| metric | value [interval] |\n|:--|--:|\n",
      spread.resamples, spread.groups, 100 * spread.confidence);
  text += fmt::format("| mAP | {} |\n", cell(result.steps.mean_ap, spread.mean_ap));
  for (std::size_t c = 0; c < data::action_count; ++c)
    text += fmt::format("| AP {} | {} |\n", data::to_code(data::all_actions[c]),
                        cell(result.steps.classes[c].ap, spread.ap[c]));
  text += fmt::format("| top-1 | {} |\n", cell(result.sequences.total.accuracy(1), spread.top1));
  text += fmt::format("| top-1, samples with a maneuver | {} |\n\n",
                      cell(result.sequences.maneuvers.accuracy(1), spread.maneuver_top1));
  return text;
}

}  // namespace

nlohmann::json step_metrics_json(const eval::StepMetrics& steps) {
  nlohmann::json ap = nlohmann::json::object(), ece = nlohmann::json::object(), positives = nlohmann::json::object();
  for (std::size_t c = 0; c < data::action_count; ++c) {
    const std::string code(data::to_code(data::all_actions[c]));
    ap[code] = optional_number(steps.classes[c].ap);
    ece[code] = steps.classes[c].ece;
    positives[code] = steps.classes[c].positives;
  }
  return {{"pairs", steps.pairs},
          {"positives", positives},
          {"mean_ap", optional_number(steps.mean_ap)},
          {"ap_classes", steps.ap_classes},
          {"ap", ap},
          {"ece", ece},
          {"mean_ece", steps.mean_ece}};
}

nlohmann::json sequence_metrics_json(const eval::SequenceMetrics& sequences) {
  nlohmann::json per_sequence = nlohmann::json::object();
  for (const auto& [name, counts] : sequences.per_sequence) per_sequence[name] = top_n(counts);
  return {{"top1", sequences.total.accuracy(1)},
          {"top2", sequences.total.accuracy(2)},
          {"top3", sequences.total.accuracy(3)},
          {"maneuvers", top_n(sequences.maneuvers)},
          {"per_sequence", per_sequence}};
}

nlohmann::json bootstrap_json(const eval::BootstrapSpread& spread) {
  const auto interval = [](const std::optional<eval::Interval>& i) {
    return i ? nlohmann::json::array({i->low, i->high}) : nlohmann::json(nullptr);
  };
  nlohmann::json ap = nlohmann::json::object();
  for (std::size_t c = 0; c < data::action_count; ++c)
    ap[std::string(data::to_code(data::all_actions[c]))] = interval(spread.ap[c]);
  return {{"resamples", spread.resamples},
          {"vehicles", spread.groups},
          {"confidence", spread.confidence},
          {"mean_ap", interval(spread.mean_ap)},
          {"ap", ap},
          {"top1", interval(spread.top1)},
          {"maneuver_top1", interval(spread.maneuver_top1)}};
}

nlohmann::json metrics_json(const PredictionEvalResult& result, const data::DatasetReader& reader,
                            const PredictionEvalOptions& options) {
  nlohmann::json out = {
      {"dataset", reader.root().string()},
      {"content_hash", data::to_hex(reader.manifest().content_hash)},
      {"split", options.split},
      {"source", result.source},
      {"truth", truth_name(options.truth)},
      {"ordered_truth", options.ordered_truth ? nlohmann::json(options.ordered_truth->string()) : nlohmann::json()},
      {"map_prefix", options.map_prefix.empty() ? nlohmann::json() : nlohmann::json(options.map_prefix)},
      {"sequence_actions", options.sequence_actions},
      {"samples", result.samples},
      {"sequences_scored", result.sequences_scored}};
  out.update(step_metrics_json(result.steps));
  out.update(sequence_metrics_json(result.sequences));
  if (result.sequences_three_actions)
    out["three_action_decoder"] = sequence_metrics_json(*result.sequences_three_actions);
  if (result.spread) out["bootstrap"] = bootstrap_json(*result.spread);
  return out;
}

void write_prediction_eval(const PredictionEvalResult& result, const data::DatasetReader& reader,
                           const PredictionEvalOptions& options, const std::filesystem::path& out,
                           const predictor::Predictions* made_predictions) {
  StagedOutputs outputs;
  const std::filesystem::path dir = outputs.replacement_folder(out);
  const std::string what = fmt::format("{} on {} ({} truth)", result.source, options.split, truth_name(options.truth));
  write_file_atomically(dir / "metrics.json", metrics_json(result, reader, options).dump(2) + "\n");

  std::string sequences = "sequence,count,top1,top2,top3\n";
  for (const auto& [name, counts] : result.sequences.table(0))
    sequences += fmt::format("\"{}\",{},{},{},{}\n", name, counts.count, counts.accuracy(1), counts.accuracy(2),
                             counts.accuracy(3));
  write_file_atomically(dir / "sequences.csv", sequences);
  write_file_atomically(dir / "samples.csv", samples_csv(result.outcomes));
  render::save_precision_recall_png(drawn(eval::pr_curves(result.steps)), "Precision-recall, " + what,
                                    dir / "pr_curves.png");
  eval::write_pr_curves_csv(result.steps, dir / "pr_curves.csv");
  render::save_reliability_png(drawn(eval::reliability_curves(result.steps)), "Reliability, " + what,
                               dir / "reliability.png");
  eval::write_calibration_csv(result.steps, dir / "calibration.csv");
  save_sequence_confusion(result.sequences.top1, "Top-1 ordered sequences, " + what, dir / "confusion_top1.csv",
                          dir / "confusion_top1.png");
  save_sequence_confusion(result.sequences.top2, "Top-2 ordered sequences, " + what, dir / "confusion_top2.csv",
                          dir / "confusion_top2.png");
  if (made_predictions) predictor::write_predictions(*made_predictions, dir / "predictions.bin");

  std::string report = fmt::format("# Evaluation of {}\n\n", result.source);
  report +=
      fmt::format("Dataset `{}` (content hash {}), split `{}`: {} samples, {} (sample, step) pairs; truth: {}{}{}.\n\n",
                  reader.root().string(), data::to_hex(reader.manifest().content_hash), options.split, result.samples,
                  result.steps.pairs, options.truth == EvalTruth::sumo ? "SUMO ground truth" : "automatic labels",
                  options.ordered_truth ? fmt::format("; ordered sequences from {} ({} samples)",
                                                      options.ordered_truth->string(), result.sequences_scored)
                                        : "",
                  options.map_prefix.empty() ? "" : fmt::format("; only the samples of maps {}*", options.map_prefix));
  report += "## Per-step AP (Table II), in %\n\n";
  report += eval::ap_table_markdown({{result.source, &result.steps}});
  report += fmt::format(
      "\nmAP is the unweighted mean over the {} classes that occur in the truth. Expected calibration error "
      "(10 bins) per class:",
      result.steps.ap_classes);
  for (std::size_t c = 0; c < data::action_count; ++c)
    report += fmt::format(" {} {:.3f}{}", data::to_code(data::all_actions[c]), result.steps.classes[c].ece,
                          c + 1 < data::action_count ? "," : ".\n\n");
  report += "## Top-N ordered sequences (Table III), accuracy in %\n\n";
  report += eval::sequence_table_markdown(result.sequences, 10);
  report += fmt::format(
      "\nSequences with at least 10 samples, by count (all of them in sequences.csv). Truth with more than two "
      "actions is always a miss for the paper's decoder. Samples with a maneuver (truth not plain cruise): {}, top-1 "
      "{:.1f} %, top-2 "
      "{:.1f} %, top-3 {:.1f} %.\n\n",
      result.sequences.maneuvers.count, 100 * result.sequences.maneuvers.accuracy(1),
      100 * result.sequences.maneuvers.accuracy(2), 100 * result.sequences.maneuvers.accuracy(3));
  if (result.sequences_three_actions) {
    const eval::SequenceMetrics& three = *result.sequences_three_actions;
    report += "### Extra rows: the three-action decoder (beyond the paper)\n\n";
    report += eval::sequence_table_markdown(three, 10);
    report += fmt::format(
        "\nThe same samples decoded into sequences of up to three actions (c, tr, c and the like can now hit). "
        "Samples with a maneuver: top-1 {:.1f} %, top-2 {:.1f} %, top-3 {:.1f} %.\n\n",
        100 * three.maneuvers.accuracy(1), 100 * three.maneuvers.accuracy(2), 100 * three.maneuvers.accuracy(3));
  }
  if (result.spread) report += spread_markdown(result, *result.spread);
  report += "Figures: pr_curves.png, reliability.png, confusion_top1.png, confusion_top2.png (CSV beside each).\n";
  write_file_atomically(dir / "report.md", report);
  outputs.commit();
}

predictor::Predictions write_baseline_predictions(const BaselineRequest& request) {
  IoPaths()
      .input_folder("--data", request.dataset)
      .input_folder("--train", request.spec.train_dataset)
      .output_file("--out", request.out)
      .check();
  validate_thread_count(request.threads, "--threads");
  request.spec.validate();
  const data::DatasetReader reader(request.dataset);
  predictor::Predictions predictions = run_baseline(request.spec, reader, request.split, request.threads);
  predictor::write_predictions(predictions, request.out);
  return predictions;
}

PredictionEvalResult run_prediction_eval(const PredictionEvalRequest& request, const ModelPredictor& model_predictor) {
  const auto* file = std::get_if<PredictionsFile>(&request.source);
  const auto* baseline = std::get_if<BaselineSpec>(&request.source);
  const auto* model = std::get_if<TrainedModel>(&request.source);
  if (model && !model_predictor)
    throw InternalError("run_prediction_eval: a trained model needs a model predictor (training::run_prediction_eval)");
  const PredictionEvalOptions& options = request.options;
  IoPaths()
      .input_folder("--data", request.dataset)
      .input_folder("--train", baseline ? baseline->train_dataset : std::filesystem::path())
      .input_folder("--model", model ? model->folder : std::filesystem::path())
      .input_file("--predictions", file ? file->path : std::filesystem::path())
      .input_file("--ordered-truth", options.ordered_truth.value_or(std::filesystem::path()))
      .output_folder("--out", request.out, FolderWrite::replaced)
      .check();
  options.validate();

  const data::DatasetReader reader(request.dataset);
  std::optional<predictor::Predictions> made;  // by a baseline or the model: written beside the scores
  predictor::Predictions read;
  if (baseline)
    made = run_baseline(*baseline, reader, options.split, options.threads);
  else if (model)
    made = model_predictor(model->folder, reader, options.split, options.threads);
  else
    read = predictor::read_predictions(file->path);
  const predictor::Predictions& predictions = made ? *made : read;
  PredictionEvalResult result = evaluate_predictions(reader, predictions, options);
  write_prediction_eval(result, reader, options, request.out, made ? &*made : nullptr);
  return result;
}

}  // namespace actseq::pipeline
