find_package(OpenCV REQUIRED core imgproc)  # PNGs with libpng (actseq::png): no imgcodecs (GDAL) here
actseq_module(eval
  SOURCES src/metrics.cpp src/report.cpp src/label_scores.cpp src/prediction_metrics.cpp src/prediction_report.cpp
          src/plot.cpp
  PUBLIC_DEPS actseq::data
  PRIVATE_DEPS fmt::fmt ${OpenCV_LIBS})
