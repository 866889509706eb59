find_package(OpenCV REQUIRED core imgproc imgcodecs)
actseq_module(eval
  SOURCES src/metrics.cpp src/report.cpp src/label_scores.cpp src/prediction_metrics.cpp src/prediction_report.cpp
          src/plot.cpp
  PUBLIC_DEPS actseq::data
  PRIVATE_DEPS fmt::fmt ${OpenCV_LIBS})
