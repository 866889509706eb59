#include "actseq/predictor/baselines.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <numeric>
#include <utility>

#include "actseq/core/error.hpp"
#include "actseq/core/parallel_for.hpp"
#include "actseq/predictor/raster.hpp"

namespace actseq::predictor {

namespace {

using data::action_count;

constexpr std::size_t kPredictChunk = 4096;  // samples decoded, then predicted in parallel: bounded memory

std::size_t future_steps_of(const data::DatasetReader& reader) { return reader.manifest().build.window.future_steps; }

}  // namespace

Predictions predict_split(const SamplePredictor& predictor, const data::DatasetReader& reader, std::string_view split,
                          unsigned threads) {
  if (future_steps_of(reader) != predictor.steps())
    throw ConfigError(fmt::format("{} predicts {} steps, the dataset {} has {} future steps", predictor.name(),
                                  predictor.steps(), reader.root().string(), future_steps_of(reader)));
  Predictions out;
  out.header = {reader.manifest().content_hash, std::string(split), predictor.name(), predictor.steps()};
  const std::size_t count = reader.size(split);
  out.positions.resize(count);
  std::iota(out.positions.begin(), out.positions.end(), std::uint64_t{0});
  out.probabilities.resize(count * out.row_values());
  std::vector<data::Sample> chunk;
  std::size_t first = 0;  // split position of chunk[0]
  const auto flush = [&] {
    parallel_for(chunk.size(), threads, [&](std::size_t i) {
      predictor.predict(chunk[i],
                        std::span<float>(out.probabilities).subspan((first + i) * out.row_values(), out.row_values()));
    });
    first += chunk.size();
    chunk.clear();
  };
  reader.for_each(split, [&](const data::Sample& sample) {
    chunk.push_back(sample);
    if (chunk.size() == kPredictChunk) flush();
  });
  flush();
  return out;
}

// --- random ---

RandomBaseline RandomBaseline::fit(const data::DatasetReader& reader, std::string_view split) {
  std::array<std::uint64_t, action_count> counts{};
  std::uint64_t total = 0;
  reader.for_each(split, [&](const data::Sample& sample) {
    for (const data::Action a : sample.future_labels) ++counts[static_cast<std::size_t>(a)];
    total += sample.future_labels.size();
  });
  if (total == 0)
    throw ConfigError(fmt::format("random baseline: split '{}' of {} has no samples", split, reader.root().string()));
  std::array<double, action_count> shares{};
  for (std::size_t c = 0; c < action_count; ++c)
    shares[c] = static_cast<double>(counts[c]) / static_cast<double>(total);
  return RandomBaseline(shares, future_steps_of(reader));
}

RandomBaseline::RandomBaseline(std::array<double, action_count> class_shares, std::size_t steps)
    : shares_(class_shares), steps_(steps) {
  double sum = 0;
  for (const double s : shares_) {
    if (!std::isfinite(s) || s < 0)
      throw ConfigError(fmt::format("random baseline: class share {} is not in [0, 1]", s));
    sum += s;
  }
  if (std::abs(sum - 1) > 1e-9) throw ConfigError(fmt::format("random baseline: class shares sum to {}, not 1", sum));
  if (steps_ == 0) throw ConfigError("random baseline: 0 steps");
}

void RandomBaseline::predict(const data::Sample& /*sample*/, std::span<float> out) const {
  if (out.size() != steps_ * action_count)
    throw ConfigError(fmt::format("random baseline: output of {} values, not {}", out.size(), steps_ * action_count));
  for (std::size_t t = 0; t < steps_; ++t)
    for (std::size_t c = 0; c < action_count; ++c) out[t * action_count + c] = static_cast<float>(shares_[c]);
}

// --- k-NN ---

void KnnParams::validate() const {
  if (k < 1 || k > 100'000) throw ConfigError(fmt::format("k-NN: k = {} (1 to 100000)", k));
}

std::vector<float> knn_feature(const data::Sample& sample) {
  const data::AgentHistory& target = sample.target_agent();
  const double heading = target_heading_rad(sample);
  const double cos_h = std::cos(heading), sin_h = std::sin(heading);
  std::vector<float> feature;
  feature.reserve(2 * target.observed.size());
  for (std::size_t step = 0; step < target.observed.size(); ++step) {
    const std::optional<data::AgentState>& s = target.observed[step];
    if (!s)
      throw InputError(fmt::format("sample {}: target absent at observed step {} (k-NN needs every step)",
                                   data::sample_id(sample), step));
    // Rotate by -heading: the heading becomes +x. Positions are relative to the origin, the target at t0.
    feature.push_back(static_cast<float>(cos_h * s->x_m + sin_h * s->y_m));
    feature.push_back(static_cast<float>(-sin_h * s->x_m + cos_h * s->y_m));
  }
  return feature;
}

// nanoflann's view of the training features: row-major, `dim` floats per point.
struct FeatureRows {
  std::vector<float> values;
  std::size_t dim = 0;
  std::size_t kdtree_get_point_count() const { return dim == 0 ? 0 : values.size() / dim; }
  float kdtree_get_pt(std::size_t point, std::size_t d) const { return values[point * dim + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box& /*box*/) const {
    return false;  // let nanoflann compute it
  }
};

struct KnnBaseline::Index {
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, FeatureRows, double>,
                                                   FeatureRows, -1, std::uint32_t>;
  FeatureRows rows;
  std::vector<data::Action> labels;  // steps per training sample
  std::size_t steps = 0;
  std::size_t k = 0;
  std::unique_ptr<Tree> tree;  // refers to `rows`: built after it is in place, never moved from it
};

KnnBaseline KnnBaseline::fit(const data::DatasetReader& reader, std::string_view split, const KnnParams& params) {
  params.validate();
  std::vector<float> features;
  std::vector<data::Action> labels;
  std::size_t feature_size = 0;
  reader.for_each(split, [&](const data::Sample& sample) {
    const std::vector<float> f = knn_feature(sample);
    if (feature_size == 0) feature_size = f.size();
    if (f.size() != feature_size)
      throw InputError(fmt::format("sample {}: {} observed steps, the first sample of '{}' has {}",
                                   data::sample_id(sample), f.size() / 2, split, feature_size / 2));
    features.insert(features.end(), f.begin(), f.end());
    labels.insert(labels.end(), sample.future_labels.begin(), sample.future_labels.end());
  });
  if (feature_size == 0)
    throw ConfigError(fmt::format("k-NN: split '{}' of {} has no samples", split, reader.root().string()));
  return KnnBaseline(std::move(features), feature_size, std::move(labels), future_steps_of(reader), params);
}

KnnBaseline::KnnBaseline(std::vector<float> features, std::size_t feature_size, std::vector<data::Action> labels,
                         std::size_t steps, const KnnParams& params)
    : index_(std::make_unique<Index>()) {
  params.validate();
  if (feature_size == 0 || features.size() % feature_size != 0)
    throw ConfigError(fmt::format("k-NN: {} feature values are not rows of {}", features.size(), feature_size));
  const std::size_t n = features.size() / feature_size;
  if (steps == 0 || labels.size() != n * steps)
    throw ConfigError(fmt::format("k-NN: {} labels for {} samples of {} steps", labels.size(), n, steps));
  if (n < params.k) throw ConfigError(fmt::format("k-NN: {} training samples, fewer than k = {}", n, params.k));
  if (n > std::numeric_limits<std::uint32_t>::max()) throw ConfigError("k-NN: more than 2^32 training samples");
  for (const float v : features)
    if (!std::isfinite(v)) throw ConfigError("k-NN: a training feature is not finite");
  index_->rows = {std::move(features), feature_size};
  index_->labels = std::move(labels);
  index_->steps = steps;
  index_->k = params.k;
  index_->tree =
      std::make_unique<Index::Tree>(feature_size, index_->rows, nanoflann::KDTreeSingleIndexAdaptorParams(16));
}

KnnBaseline::KnnBaseline(KnnBaseline&&) noexcept = default;
KnnBaseline& KnnBaseline::operator=(KnnBaseline&&) noexcept = default;
KnnBaseline::~KnnBaseline() = default;

std::string KnnBaseline::name() const { return fmt::format("knn-{}", index_->k); }
std::size_t KnnBaseline::steps() const { return index_->steps; }
std::size_t KnnBaseline::training_size() const { return index_->rows.kdtree_get_point_count(); }

std::vector<std::size_t> KnnBaseline::neighbours(std::span<const float> feature) const {
  const Index& index = *index_;
  if (feature.size() != index.rows.dim)
    throw ConfigError(
        fmt::format("k-NN: query of {} values, the training features have {}", feature.size(), index.rows.dim));
  for (const float v : feature)
    if (!std::isfinite(v)) throw ConfigError("k-NN: a query feature is not finite");
  const std::size_t k = index.k;
  // One more than k: if the (k+1)-th is farther than the k-th, no point outside the result ties with the k-th.
  const std::size_t wanted = std::min(k + 1, training_size());
  std::vector<std::uint32_t> ids(wanted);
  std::vector<double> distances(wanted);
  const std::size_t found = index.tree->knnSearch(feature.data(), wanted, ids.data(), distances.data());
  std::vector<std::pair<double, std::uint32_t>> nearest;
  if (found > k && distances[k] == distances[k - 1]) {
    // A tie across the k-th place: every point at most that far, then the lowest positions among equals.
    std::vector<std::pair<std::uint32_t, double>> within;
    const double radius = std::nextafter(distances[k - 1], std::numeric_limits<double>::infinity());
    index.tree->radiusSearch(feature.data(), radius, within, nanoflann::SearchParams(32, 0, false));
    for (const auto& [id, d] : within) nearest.emplace_back(d, id);
  } else {
    for (std::size_t i = 0; i < found; ++i) nearest.emplace_back(distances[i], ids[i]);
  }
  std::sort(nearest.begin(), nearest.end());
  nearest.resize(std::min(k, nearest.size()));
  std::vector<std::size_t> out;
  out.reserve(nearest.size());
  for (const auto& [d, id] : nearest) out.push_back(id);
  return out;
}

void KnnBaseline::predict(const data::Sample& sample, std::span<float> out) const {
  const Index& index = *index_;
  if (out.size() != index.steps * action_count)
    throw ConfigError(fmt::format("k-NN: output of {} values, not {}", out.size(), index.steps * action_count));
  const std::vector<std::size_t> near = neighbours(knn_feature(sample));
  std::vector<std::uint32_t> counts(out.size(), 0);
  for (const std::size_t n : near)
    for (std::size_t t = 0; t < index.steps; ++t)
      ++counts[t * action_count + static_cast<std::size_t>(index.labels[n * index.steps + t])];
  const auto k = static_cast<double>(near.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(counts[i] / k);
}

}  // namespace actseq::predictor
