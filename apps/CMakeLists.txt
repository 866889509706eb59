find_package(CLI11 REQUIRED)
add_executable(actseq main.cpp)
target_link_libraries(actseq PRIVATE actseq::core actseq::map actseq::data CLI11::CLI11 fmt::fmt actseq_build_options)
