#include "actseq/eval/report.hpp"

#include <fmt/format.h>

#include "actseq/core/atomic_file.hpp"

namespace actseq::eval {

void write_confusion_csv(const ConfusionMatrix& matrix, const std::filesystem::path& path) {
  std::string out = "truth\\predicted";
  for (Action p : data::all_actions) out += fmt::format(",{}", data::to_code(p));
  out += '\n';
  for (Action t : data::all_actions) {
    out += data::to_code(t);
    for (Action p : data::all_actions) out += fmt::format(",{}", matrix.at(t, p));
    out += '\n';
  }
  write_file_atomically(path, out);
}

std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string out = "|";
  for (const auto& h : header) out += " " + h + " |";
  out += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) out += " --- |";
  out += "\n";
  for (const auto& row : rows) {
    out += "|";
    for (const auto& c : row) out += " " + c + " |";
    out += "\n";
  }
  return out;
}

}  // namespace actseq::eval
