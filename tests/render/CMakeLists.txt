actseq_test(test_render SOURCES test_canvas.cpp test_draw.cpp test_lane_graph_drawing.cpp DEPS actseq::render)
