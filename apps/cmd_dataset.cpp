// actseq dataset stats | dataset check: the label table of a dataset folder, and its golden regression check.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/data/dataset.hpp"
#include "actseq/data/dataset_stats.hpp"
#include "commands.hpp"

namespace actseq::cli {

namespace {

struct StatsOptions {
  std::string dataset;
  std::string out_dir;  // default: <dataset>/stats
};

struct CheckOptions {
  std::string dataset;
  std::string golden;
  bool write = false;
};

void run_stats(const StatsOptions& options) {
  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path(options.dataset) / "stats"
                                                            : std::filesystem::path(options.out_dir);
  const data::DatasetStats stats = data::write_verified_stats(options.dataset, out);
  fmt::print("{}\nwrote {}, {} and {}\n", data::format_stats_markdown(stats), (out / "label_distribution.md").string(),
             (out / "label_distribution.csv").string(), (out / "windows.csv").string());
}

void run_check(const CheckOptions& options) {
  const data::GoldenCheck check = data::check_golden(options.dataset, options.golden, options.write);
  if (options.write) {
    fmt::print("wrote {} (content hash {})\n", options.golden, data::to_hex(check.content_hash));
    return;
  }
  if (check.differences.empty()) {
    fmt::print("{} matches {} (content hash {})\n", options.dataset, options.golden, data::to_hex(check.content_hash));
    return;
  }
  for (const std::string& line : check.differences) fmt::print("{}\n", line);
  std::fflush(stdout);  // the lines before main's one-line error
  throw Error(fmt::format("{} differs from {}: {} difference{} (listed above)", options.dataset, options.golden,
                          check.differences.size(), check.differences.size() == 1 ? "" : "s"));
}

}  // namespace

void register_dataset_commands(CLI::App& dataset_group) {
  CLI::App* group = &dataset_group;
  group->require_subcommand(1);

  auto stats = std::make_shared<StatsOptions>();
  CLI::App* stats_cmd = group->add_subcommand(
      "stats",
      "Print the paper's Table I for a dataset: per split, the sample count and the share of future steps "
      "per action (c, tl, tr, ll, lr); then the labelable fraction of candidate windows and why the rest "
      "were excluded. Writes label_distribution.md, label_distribution.csv and windows.csv.");
  stats_cmd->add_option("OUT", stats->dataset, "Dataset folder (with manifest.json)")->required();
  stats_cmd->add_option("--out", stats->out_dir, "Folder for the tables (default: OUT/stats)");
  stats_cmd->footer("Example:\n  actseq dataset stats datasets/argoverse-train-val");
  stats_cmd->callback([stats] { run_stats(*stats); });

  auto check = std::make_shared<CheckOptions>();
  CLI::App* check_cmd = group->add_subcommand(
      "check",
      "Verify every shard's checksum and compare the dataset's statistics and content hash with a golden "
      "file. Exit 0 when equal; otherwise one line per difference (split, action share, exclusion reason, "
      "hash: expected vs actual) and exit 1.");
  check_cmd->add_option("OUT", check->dataset, "Dataset folder (with manifest.json)")->required();
  check_cmd->add_option("--golden", check->golden, "Golden JSON file")->required();
  check_cmd->add_flag("--write", check->write, "Create or update the golden file from the dataset instead");
  check_cmd->footer(
      "Examples:\n  actseq dataset check out/sumo-small --golden tests/golden/sumo-small.json\n"
      "  actseq dataset check out/sumo-small --golden tests/golden/sumo-small.json --write");
  check_cmd->callback([check] { run_check(*check); });
}

}  // namespace actseq::cli
