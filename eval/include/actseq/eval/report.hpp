// Report writers: confusion matrices as CSV (render draws their heat maps), Markdown tables.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "actseq/eval/metrics.hpp"

namespace actseq::eval {

// CSV with a header row of predicted codes; one row per truth action: raw counts.
void write_confusion_csv(const ConfusionMatrix& matrix, const std::filesystem::path& path);

// A Markdown table: header cells, then rows of cells.
std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

}  // namespace actseq::eval
