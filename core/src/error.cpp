#include "actseq/core/error.hpp"

#include <fmt/format.h>

namespace actseq {

std::string located(const std::string& file, std::optional<long> line, const std::string& what) {
  if (line) return fmt::format("{}:{}: {}", file, *line, what);
  return fmt::format("{}: {}", file, what);
}

InputError::InputError(const std::string& file, std::optional<long> line, const std::string& what)
    : Error(located(file, line, what)) {}

std::string join_problems(const std::vector<std::string>& problems, std::size_t max_listed) {
  std::string out = fmt::format("{} problem{}", problems.size(), problems.size() == 1 ? "" : "s");
  for (std::size_t i = 0; i < problems.size() && i < max_listed; ++i) out += (i == 0 ? ": " : "; ") + problems[i];
  if (problems.size() > max_listed) out += fmt::format("; ... and {} more", problems.size() - max_listed);
  return out;
}

}  // namespace actseq
