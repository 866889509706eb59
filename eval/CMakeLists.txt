# Data only: metrics, confusion matrices, PR points, calibration bins, CSV and Markdown; render draws the figures.
actseq_module(eval
  SOURCES src/metrics.cpp src/report.cpp src/label_scores.cpp src/prediction_metrics.cpp src/prediction_report.cpp
    src/bootstrap.cpp
  PUBLIC_DEPS actseq::data
  PRIVATE_DEPS fmt::fmt)
