actseq_module(data
  SOURCES src/track.cpp src/action.cpp src/argoverse_csv.cpp
  PUBLIC_DEPS actseq::core actseq::map
  PRIVATE_DEPS fmt::fmt)
