actseq_module(core SOURCES src/error.cpp src/atomic_file.cpp src/parse.cpp PUBLIC_DEPS fmt::fmt)
