// The baselines the network is measured against (the paper's "Baseline Model" and a floor): per-step action
// probabilities learnt from nothing but the training split's trajectories and automatic future labels.
//
// - random: the share of each action over all future steps of the training split, the same for every step and
//   sample (its AP per class is the class's share: what ranking by chance gives).
// - k-NN (the paper's adaptation of Argoverse's nearest-neighbour forecaster; k = 9, 50, 100): the feature of a
//   sample is its target's observed positions relative to t0, in the target's frame at t0 (x ahead along
//   target_heading_rad, the raster's heading rule without its lane fallback: k-NN reads no map; y to the left),
//   flattened (x0, y0, x1, y1, ...); Euclidean distance in a KD-tree (nanoflann); the prediction is the per-step mean
//   of the k nearest training samples' future labels. Neighbours at equal distance are taken in training-position
//   order, so the result never depends on the tree's traversal or the thread count.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "actseq/data/action.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/predictor/predictions.hpp"

namespace actseq::predictor {

// A predictor of steps x 5 probabilities per sample, for predict_split.
class SamplePredictor {
 public:
  virtual ~SamplePredictor() = default;
  virtual std::string name() const = 0;  // the predictions file's source ("random", "knn-50")
  virtual std::size_t steps() const = 0;
  // Writes steps x 5 probabilities of `sample` into `out` (size steps x 5). Thread-safe.
  virtual void predict(const data::Sample& sample, std::span<float> out) const = 0;
};

// Predictions of every sample of `split`, in split order, predicted on `threads` threads (0 = all cores); the
// header names the dataset's content hash. ConfigError when the dataset's future steps differ from the predictor's.
Predictions predict_split(const SamplePredictor& predictor, const data::DatasetReader& reader, std::string_view split,
                          unsigned threads = 0);

class RandomBaseline final : public SamplePredictor {
 public:
  // The class shares of the future labels of `split`; ConfigError when it has no samples.
  static RandomBaseline fit(const data::DatasetReader& reader, std::string_view split);
  // ConfigError unless the shares are finite, >= 0 and sum to 1.
  RandomBaseline(std::array<double, data::action_count> class_shares, std::size_t steps);

  std::string name() const override { return "random"; }
  std::size_t steps() const override { return steps_; }
  void predict(const data::Sample& sample, std::span<float> out) const override;
  const std::array<double, data::action_count>& class_shares() const { return shares_; }

 private:
  std::array<double, data::action_count> shares_;
  std::size_t steps_;
};

struct KnnParams {
  std::size_t k = 9;      // the paper: 9, 50, 100
  void validate() const;  // ConfigError unless 1 <= k <= 100000
};

// The k-NN feature of a sample (see above): 2 x observed steps floats. InputError naming the sample when its target
// is absent at an observed step.
std::vector<float> knn_feature(const data::Sample& sample);

class KnnBaseline final : public SamplePredictor {
 public:
  // Fits on every sample of `split` (feature and automatic future labels). ConfigError when the split has fewer
  // samples than k.
  static KnnBaseline fit(const data::DatasetReader& reader, std::string_view split, const KnnParams& params);
  // From features (one row of `feature_size` per training sample, in training-position order) and their future
  // labels (`steps` per sample).
  KnnBaseline(std::vector<float> features, std::size_t feature_size, std::vector<data::Action> labels,
              std::size_t steps, const KnnParams& params);
  KnnBaseline(KnnBaseline&&) noexcept;
  KnnBaseline& operator=(KnnBaseline&&) noexcept;
  ~KnnBaseline() override;

  std::string name() const override;
  std::size_t steps() const override;
  void predict(const data::Sample& sample, std::span<float> out) const override;

  // Training positions of the k nearest samples to `feature`, nearest first, equal distances by position.
  std::vector<std::size_t> neighbours(std::span<const float> feature) const;
  std::size_t training_size() const;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
};

}  // namespace actseq::predictor
