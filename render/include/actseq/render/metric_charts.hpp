// Figures of evaluation results drawn from plain numbers (render does not know eval): precision-recall curves and
// reliability diagrams on the unit square, one curve per action in its action colour, and confusion heat maps of the
// five actions and of ordered action sequences. Every figure is written atomically as a PNG.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "actseq/data/action.hpp"

namespace actseq::render {

// One action's curve on the unit square, drawn in action_colour(action): points (x[i], y[i]) in [0, 1] (clamped
// when drawn) and the legend text beside the axes.
struct ActionCurve {
  data::Action action = data::Action::cruise;
  std::string legend;
  std::vector<double> x;
  std::vector<double> y;  // same size as x
};

// 720 x 600 px, recall on x and precision on y. Each curve's points are its operating points (recall, precision),
// highest threshold first, drawn as steps: precision holds until recall reaches the next point (the rectangles of the
// average-precision sum). ConfigError when a curve's x and y differ in size.
void save_precision_recall_png(const std::vector<ActionCurve>& curves, const std::string& title,
                               const std::filesystem::path& path);

// 720 x 600 px, mean predicted probability on x and observed share on y: a dot at every point (one per calibration
// bin with samples) joined by a line, and the dashed diagonal of perfect calibration. ConfigError as above.
void save_reliability_png(const std::vector<ActionCurve>& curves, const std::string& title,
                          const std::filesystem::path& path);

template <typename T>
using ActionGrid = std::array<std::array<T, data::action_count>, data::action_count>;

// The confusion matrix of the five actions: rows truth, columns predicted, both in data::all_actions order.
struct ActionConfusionFigure {
  std::string title;
  ActionGrid<std::uint64_t> counts{};
  ActionGrid<double> row_shares{};  // each cell's share of its row's samples, in [0, 1] (an empty row is all 0)
};

// Heat map of the row shares in percent (darker blue = larger), counts in small print under each percentage.
void save_action_confusion_png(const ActionConfusionFigure& figure, const std::filesystem::path& path);

// The confusion matrix of ordered sequences as it is shown: rows truth, columns predicted, both `labels`.
struct SequenceConfusionFigure {
  std::string title;
  std::vector<std::string> labels;
  std::vector<std::vector<double>> row_shares;  // [truth][predicted], share of the row's samples: rows sum to ranks
  std::size_t ranks = 1;                        // predictions counted per sample (top-2: 2)
  std::uint64_t min_truth_samples = 10;         // told in the footnote: the rows shown have at least this many
};

// Heat map in whole percent of the row ("<1" for a rare confusion, nothing for none), 62 px cells, at least 520 px
// wide. ConfigError when row_shares is not labels.size() x labels.size().
void save_sequence_confusion_png(const SequenceConfusionFigure& figure, const std::filesystem::path& path);

}  // namespace actseq::render
