// Line plots on the unit square (precision-recall curves, reliability diagrams) drawn with OpenCV (private to eval).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace actseq::eval::plot {

struct Series {
  std::string label;                // legend text
  cv::Scalar colour;                // BGR
  std::vector<cv::Point2d> points;  // in [0, 1] x [0, 1]
  bool markers = false;             // a dot at every point (few points: reliability bins)
};

struct UnitSquarePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool diagonal = false;  // the dashed y = x of perfect calibration
  std::vector<Series> series;
};

// The colour of each action class in every figure (c grey, tl blue, tr orange, ll green, lr red).
cv::Scalar class_colour(std::size_t class_index);

cv::Mat draw(const UnitSquarePlot& plot);

}  // namespace actseq::eval::plot
