actseq_module(data
  SOURCES src/track.cpp src/action.cpp
  PUBLIC_DEPS actseq::core actseq::map
  PRIVATE_DEPS fmt::fmt)
