find_package(TBB REQUIRED)
actseq_module(labeler
  SOURCES src/params.cpp src/smoother.cpp src/lane_assignment.cpp src/lane_models.cpp src/lateral_fit.cpp src/actions.cpp
          src/labeler.cpp src/label_io.cpp src/not_labelable.cpp
  PUBLIC_DEPS actseq::map actseq::data nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt TBB::tbb)
