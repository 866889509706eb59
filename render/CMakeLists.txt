find_package(OpenCV REQUIRED core imgproc videoio)  # PNGs with libpng (actseq::png): no imgcodecs (GDAL) here
actseq_module(render
  SOURCES src/canvas.cpp src/draw.cpp src/lane_graph_drawing.cpp src/labelled_track_drawing.cpp src/raster_grid.cpp
          src/line_chart.cpp src/replay_video.cpp
  PUBLIC_DEPS actseq::map actseq::data
  PRIVATE_DEPS fmt::fmt ${OpenCV_LIBS})  # OpenCV stays inside render (render/src/opencv_view.hpp)
