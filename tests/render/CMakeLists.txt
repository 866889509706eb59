find_package(OpenCV REQUIRED core imgproc imgcodecs videoio)  # the tests compare whole images with OpenCV
actseq_test(test_render SOURCES test_canvas.cpp test_draw.cpp test_lane_graph_drawing.cpp DEPS actseq::render ${OpenCV_LIBS})
actseq_test(test_render_raster_grid SOURCES test_raster_grid.cpp DEPS actseq::render)
actseq_test(test_render_line_chart SOURCES test_line_chart.cpp DEPS actseq::render ${OpenCV_LIBS})
actseq_test(test_render_replay_video SOURCES test_replay_video.cpp DEPS actseq::render ${OpenCV_LIBS})
# PR curves, reliability diagrams and confusion heat maps, read back with OpenCV.
actseq_test(test_render_metric_charts SOURCES test_metric_charts.cpp DEPS actseq::render ${OpenCV_LIBS})
# render::png read back with libpng's own decoder (not with the encoder's OpenCV).
find_package(PNG REQUIRED)
actseq_test(test_render_png SOURCES test_png.cpp DEPS actseq::render PNG::PNG)
