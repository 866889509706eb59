// Runs the built actseq binary with arguments and captures its exit code, stdout and stderr (for CLI tests).
#pragma once

#include <sys/wait.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "actseq/test/scratch_dir.hpp"

namespace actseq::test {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
  // Lines of stderr, without the trailing empty one.
  std::vector<std::string> err_lines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `arguments` are passed through the shell as written: quote them there if needed.
inline CliResult run_actseq(const std::string& arguments) {
  const ScratchDir dir;
  const std::string command = std::string("'") + ACTSEQ_BINARY + "' " + arguments + " >'" + (dir / "out").string() +
                              "' 2>'" + (dir / "err").string() + "'";
  const int status = std::system(command.c_str());
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = slurp(dir / "out");
  result.err = slurp(dir / "err");
  return result;
}

inline std::string fixture(const std::string& name) { return std::string(TEST_DATA_DIR) + "/cli/" + name; }

// Width and height from a PNG's IHDR chunk; {0, 0} if the bytes are not a PNG.
inline std::pair<std::uint32_t, std::uint32_t> png_size(const std::filesystem::path& path) {
  const std::string bytes = slurp(path);
  if (bytes.size() < 24 || bytes.compare(1, 3, "PNG") != 0 || bytes.compare(12, 4, "IHDR") != 0) return {0, 0};
  const auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

}  // namespace actseq::test
