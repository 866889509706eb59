// The metrics of `actseq eval` on numpy arrays (AP per class and their mean, calibration error, top-N accuracy of
// the decoded ordered sequences), the decoder itself, and the predictions file that `actseq eval --predictions`
// scores, so that a model trained in Python is scored by the same code as actseq's own.
#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/data/action.hpp"
#include "actseq/eval/metrics.hpp"
#include "actseq/eval/prediction_metrics.hpp"
#include "actseq/pipeline/prediction_eval.hpp"
#include "actseq/predictor/ordered_sequences.hpp"
#include "actseq/predictor/predictions.hpp"
#include "bindings.hpp"

namespace actseq::python {

namespace {

using Floats = py::array_t<float, py::array::c_style | py::array::forcecast>;
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Longs = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

// Probabilities [samples, steps, 5] (float32, C order: taken without a copy when they are already so) and labels
// [samples, steps] (integers 0..4), checked against each other.
struct ScoredArrays {
  Floats probabilities;
  std::size_t samples = 0;
  std::size_t steps = 0;
  std::vector<data::Action> truth;
};

// Refuses a NaN or infinite probability, naming where it is, as `actseq eval --predictions` does: a NaN would
// otherwise reach the metrics' sorting (which NaN breaks) with the GIL released.
void require_finite(const float* values, std::size_t samples, std::size_t steps) {
  for (std::size_t i = 0; i < samples * steps * data::action_count; ++i)
    if (!std::isfinite(values[i]))
      throw ConfigError(fmt::format("probabilities: sample {}, step {}: class {} is not finite",
                                    i / (steps * data::action_count), i / data::action_count % steps,
                                    data::to_code(data::all_actions[i % data::action_count])));
}

ScoredArrays scored_arrays(const py::handle& probabilities, const py::handle& truth) {
  ScoredArrays out;
  out.probabilities = Floats::ensure(probabilities);
  if (!out.probabilities || out.probabilities.ndim() != 3 || out.probabilities.shape(2) != 5)
    throw ConfigError("probabilities: a float array [samples, steps, 5] (classes c, tl, tr, ll, lr)");
  out.samples = static_cast<std::size_t>(out.probabilities.shape(0));
  out.steps = static_cast<std::size_t>(out.probabilities.shape(1));
  require_finite(out.probabilities.data(), out.samples, out.steps);
  const Longs labels = Longs::ensure(truth);
  if (!labels || labels.ndim() != 2 || static_cast<std::size_t>(labels.shape(0)) != out.samples ||
      static_cast<std::size_t>(labels.shape(1)) != out.steps)
    throw ConfigError(
        fmt::format("truth: an integer array [samples, steps] = [{}, {}] of labels 0..4", out.samples, out.steps));
  out.truth.reserve(out.samples * out.steps);
  const std::int64_t* values = labels.data();
  for (std::size_t i = 0; i < out.samples * out.steps; ++i) {
    if (values[i] < 0 || values[i] >= static_cast<std::int64_t>(data::action_count))
      throw ConfigError(fmt::format("truth: label {} at sample {}, step {} is not one of 0..4 (c, tl, tr, ll, lr)",
                                    values[i], i / out.steps, i % out.steps));
    out.truth.push_back(data::all_actions[static_cast<std::size_t>(values[i])]);
  }
  return out;
}

std::span<const float> values(const ScoredArrays& a) {
  return {a.probabilities.data(), a.samples * a.steps * data::action_count};
}

eval::StepMetrics step_metrics(const py::handle& probabilities, const py::handle& truth) {
  const ScoredArrays a = scored_arrays(probabilities, truth);
  const py::gil_scoped_release unlocked;
  return eval::score_steps({values(a), a.steps}, a.truth);
}

eval::SequenceMetrics sequence_metrics(const py::handle& probabilities, const py::handle& truth,
                                       std::size_t max_actions) {
  const ScoredArrays a = scored_arrays(probabilities, truth);
  if (max_actions != predictor::kPaperSequenceActions && max_actions != predictor::kMaxSequenceActions)
    throw ConfigError(fmt::format("max_actions {}: 2 (the paper's decoder) or 3", max_actions));
  const py::gil_scoped_release unlocked;
  const std::size_t row = a.steps * data::action_count;
  std::vector<eval::ActionSequence> truth_sequences;
  std::vector<std::vector<eval::ActionSequence>> ranked;
  for (std::size_t i = 0; i < a.samples; ++i) {
    truth_sequences.push_back(
        data::ordered_sequence({a.truth.begin() + static_cast<std::ptrdiff_t>(i * a.steps),
                                a.truth.begin() + static_cast<std::ptrdiff_t>((i + 1) * a.steps)}));
    std::vector<eval::ActionSequence> sequences;
    for (predictor::ScoredSequence& s :
         predictor::most_likely_sequences(values(a).subspan(i * row, row), eval::kTopRanks, max_actions))
      sequences.push_back(std::move(s.actions));
    ranked.push_back(std::move(sequences));
  }
  return eval::score_sequences(truth_sequences, ranked);
}

py::object optional_float(const std::optional<double>& value) {
  return value ? py::object(py::float_(*value)) : py::object(py::none());
}

py::dict predictions_dict(predictor::Predictions&& predictions) {
  py::dict out;
  const auto n = static_cast<py::ssize_t>(predictions.size());
  const auto steps = static_cast<py::ssize_t>(predictions.header.steps);
  out["dataset_hash"] = predictions.header.dataset_content_hash;
  out["split"] = predictions.header.split;
  out["source"] = predictions.header.source;
  out["positions"] = owning_array(std::move(predictions.positions));
  out["probabilities"] = owning_array(std::move(predictions.probabilities), {n, steps, 5});
  return out;
}

// The rows' positions in the split: integers >= 0 (integral floats accepted), one per row; a negative or
// fractional value is refused rather than wrapped or truncated by a cast to uint64.
std::vector<std::uint64_t> sample_positions(const py::object& positions, std::size_t n) {
  const auto what = [n] { return fmt::format("positions: {} sample positions in the split, one per row", n); };
  const py::array given = py::array::ensure(positions);
  if (!given || given.ndim() != 1 || static_cast<std::size_t>(given.size()) != n) throw ConfigError(what());
  std::vector<std::uint64_t> out(n);
  const char kind = given.dtype().kind();
  if (kind == 'u') {
    const auto u = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(given);
    std::copy(u.data(), u.data() + n, out.begin());
  } else if (kind == 'i' || kind == 'f') {
    const Doubles d = Doubles::ensure(given);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = d.data()[i];
      if (!std::isfinite(v) || v < 0 || v != std::floor(v) || v >= 0x1p63)
        throw ConfigError(fmt::format("positions[{}] is {}, not an integer >= 0", i, v));
      out[i] = static_cast<std::uint64_t>(v);
    }
  } else {
    throw ConfigError(what() + fmt::format(" (integers, not dtype kind '{}')", kind));
  }
  return out;
}

void write_predictions_file(const std::filesystem::path& path, const py::handle& probabilities,
                            std::uint64_t dataset_hash, const std::string& split, const std::string& source,
                            const py::object& positions) {
  const Floats rows = Floats::ensure(probabilities);
  if (!rows || rows.ndim() != 3 || rows.shape(2) != 5)
    throw ConfigError("probabilities: a float array [samples, steps, 5] (classes c, tl, tr, ll, lr)");
  const auto n = static_cast<std::size_t>(rows.shape(0));
  const auto steps = static_cast<std::size_t>(rows.shape(1));
  std::vector<std::uint64_t> where(n);
  if (positions.is_none()) {
    for (std::size_t i = 0; i < n; ++i) where[i] = i;
  } else {
    where = sample_positions(positions, n);
  }
  const py::gil_scoped_release unlocked;
  predictor::PredictionsWriter writer(path, {dataset_hash, split, source, steps}, n);
  const std::size_t row = steps * data::action_count;
  for (std::size_t i = 0; i < n; ++i) writer.add(where[i], {rows.data() + i * row, row});
  writer.commit();
}

}  // namespace

void register_metrics(py::module_& module) {
  module.def(
      "average_precision",
      [](const py::handle& scores, const py::handle& positive) -> py::object {
        const Doubles s = Doubles::ensure(scores);
        // Read as doubles so that 0.7 or 256 is seen and refused instead of cast to a uint8 0.
        const Doubles p = Doubles::ensure(positive);
        if (!s || !p || s.ndim() != 1 || p.ndim() != 1 || s.size() != p.size())
          throw ConfigError("average_precision: scores and positive must be 1-d arrays of one length");
        std::vector<std::uint8_t> is_positive(static_cast<std::size_t>(p.size()));
        for (std::size_t i = 0; i < is_positive.size(); ++i) {
          if (p.data()[i] != 0.0 && p.data()[i] != 1.0)
            throw ConfigError(fmt::format("average_precision: positive[{}] is {}, not a bool or 0/1", i, p.data()[i]));
          is_positive[i] = p.data()[i] == 1.0 ? 1 : 0;
        }
        return optional_float(eval::average_precision({s.data(), static_cast<std::size_t>(s.size())}, is_positive));
      },
      py::arg("scores"), py::arg("positive"),
      "Non-interpolated average precision of scores for a binary truth (scikit-learn's average_precision_score; "
      "tied scores are one threshold). None when there is no positive.");
  module.def(
      "class_ap",
      [](const py::handle& probabilities, const py::handle& truth) {
        const eval::StepMetrics m = step_metrics(probabilities, truth);
        py::dict out;
        for (std::size_t c = 0; c < data::action_count; ++c)
          out[py::str(std::string(data::to_code(data::all_actions[c])))] = optional_float(m.classes[c].ap);
        return out;
      },
      py::arg("probabilities"), py::arg("truth"),
      "AP of each class over all (sample, step) pairs: {'c': ..., 'tl': ..., ...}, None for a class the truth "
      "never has. probabilities float [samples, steps, 5], truth int [samples, steps].");
  module.def(
      "mean_ap",
      [](const py::handle& probabilities, const py::handle& truth) {
        return optional_float(step_metrics(probabilities, truth).mean_ap);
      },
      py::arg("probabilities"), py::arg("truth"),
      "Unweighted mean of the classes' AP (classes absent from the truth left out), as actseq eval's mean_ap; "
      "None when no class occurs.");
  module.def(
      "ece",
      [](const py::handle& probabilities, const py::handle& truth) {
        const eval::StepMetrics m = step_metrics(probabilities, truth);
        py::dict out;
        for (std::size_t c = 0; c < data::action_count; ++c)
          out[py::str(std::string(data::to_code(data::all_actions[c])))] = m.classes[c].ece;
        out["mean"] = m.mean_ece;
        return out;
      },
      py::arg("probabilities"), py::arg("truth"),
      "Expected calibration error per class over 10 equal bins, and 'mean' (actseq eval's ece and mean_ece).");
  module.def(
      "top_n_accuracy",
      [](const py::handle& probabilities, const py::handle& truth, std::size_t max_actions) {
        return to_python(pipeline::sequence_metrics_json(sequence_metrics(probabilities, truth, max_actions)));
      },
      py::arg("probabilities"), py::arg("truth"), py::arg("max_actions") = predictor::kPaperSequenceActions,
      "Top-1/2/3 accuracy of the decoded ordered sequences against the truth's (run-length collapse of each "
      "sample's labels): {'top1', 'top2', 'top3', 'maneuvers': {count, top1..3}, 'per_sequence': {'c,ll': ...}}, "
      "as in actseq eval's metrics.json. max_actions 3 lets the decoder propose three actions.");
  module.def(
      "evaluate",
      [](const py::handle& probabilities, const py::handle& truth) {
        nlohmann::json out = pipeline::step_metrics_json(step_metrics(probabilities, truth));
        out.update(
            pipeline::sequence_metrics_json(sequence_metrics(probabilities, truth, predictor::kPaperSequenceActions)));
        return to_python(out);
      },
      py::arg("probabilities"), py::arg("truth"),
      "Every metric of actseq eval's metrics.json from arrays: pairs, positives, mean_ap, ap_classes, ap, ece, "
      "mean_ece, top1, top2, top3, maneuvers, per_sequence.");
  module.def(
      "most_likely_sequences",
      [](const py::handle& probabilities, std::size_t count, std::size_t max_actions) {
        const Floats p = Floats::ensure(probabilities);
        if (!p || p.ndim() != 2 || p.shape(1) != 5)
          throw ConfigError("probabilities: a float array [steps, 5] (one sample)");
        require_finite(p.data(), 1, static_cast<std::size_t>(p.shape(0)));
        std::vector<predictor::ScoredSequence> found;
        {
          const py::gil_scoped_release unlocked;
          found = predictor::most_likely_sequences({p.data(), static_cast<std::size_t>(p.size())}, count, max_actions);
        }
        py::list out;
        for (const predictor::ScoredSequence& s : found) {
          py::list actions;
          for (const data::Action a : s.actions) actions.append(std::string(data::to_code(a)));
          py::dict item;
          item["actions"] = actions;
          item["score"] = s.score;
          std::vector<std::size_t> switches;
          if (s.second_action_from_step) switches.push_back(*s.second_action_from_step);
          if (s.third_action_from_step) switches.push_back(*s.third_action_from_step);
          item["switch_steps"] = switches;
          out.append(item);
        }
        return out;
      },
      py::arg("probabilities"), py::arg("count") = 3, py::arg("max_actions") = predictor::kPaperSequenceActions,
      "The `count` most likely ordered sequences of one sample's [steps, 5] probabilities, best first: dicts "
      "{'actions': ['c', 'll'], 'score', 'switch_steps': [first step of each later action]}.");
  module.def(
      "read_predictions",
      [](const std::filesystem::path& path) {
        predictor::Predictions predictions;
        {
          const py::gil_scoped_release unlocked;
          predictions = predictor::read_predictions(path);
        }
        return predictions_dict(std::move(predictions));
      },
      py::arg("path"),
      "A predictions file (actseq predict, actseq baseline): {'probabilities': float32 [n, steps, 5], 'positions': "
      "uint64 [n] (in the split), 'split', 'source', 'dataset_hash'}.");
  module.def("write_predictions", &write_predictions_file, py::arg("path"), py::arg("probabilities"), py::kw_only(),
             py::arg("dataset_hash"), py::arg("split"), py::arg("source"), py::arg("positions") = py::none(),
             "Writes probabilities [n, steps, 5] as a predictions file that `actseq eval --predictions` scores "
             "(dataset_hash: Dataset.content_hash; positions: the rows' samples in the split, default 0..n-1). "
             "Every row must be a distribution per step; written atomically.");
}

}  // namespace actseq::python
