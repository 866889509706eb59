find_package(OpenCV REQUIRED core imgproc videoio)  # PNGs with libpng (render/png.hpp): no imgcodecs (GDAL) here
find_package(PNG REQUIRED)
actseq_module(render
  SOURCES src/canvas.cpp src/draw.cpp src/lane_graph_drawing.cpp src/labelled_track_drawing.cpp src/raster_grid.cpp
          src/line_chart.cpp src/unit_square_charts.cpp src/confusion_charts.cpp src/replay_video.cpp src/png.cpp
          src/map_picture.cpp
  PUBLIC_DEPS actseq::map actseq::data
  PRIVATE_DEPS fmt::fmt ${OpenCV_LIBS} PNG::PNG)  # OpenCV stays inside render (render/src/opencv_view.hpp)
