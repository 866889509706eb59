// The command table (apps/command_table.cpp) against the built binaries: each row's command is listed by the binary
// the row names and by no other, `actseq --help` lists the commands in their order, and the router sends every heavy
// row's words to its binary (and a light row's words to none).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "cli_runner.hpp"
#include "command_table.hpp"
#include "handover.hpp"

namespace actseq::test {
namespace {

namespace fs = std::filesystem;
using cli::Binary;
using cli::CommandRow;

constexpr Binary kBinaries[] = {Binary::light, Binary::sim, Binary::torch, Binary::replay};

fs::path binary_path(Binary binary) { return fs::path(ACTSEQ_BINARY).parent_path() / cli::binary_info(binary).file; }

// `text` with every `path` written as "ACTSEQ" (a help's usage line names the binary that printed it).
std::string without_path(std::string text, const std::string& path) {
  for (std::size_t at; (at = text.find(path)) != std::string::npos;) text.replace(at, path.size(), "ACTSEQ");
  return text;
}

// `binary arguments`, stdout and stderr together (for help texts).
std::string output_of(const fs::path& binary, const std::string& arguments, int* exit_code = nullptr) {
  const ScratchDir dir;
  const std::string command = "'" + binary.string() + "' " + arguments + " >'" + (dir / "out").string() + "' 2>&1";
  const int status = std::system(command.c_str());
  if (exit_code) *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return slurp(dir / "out");
}

// The names a help text lists under "Subcommands:", in order, each with the first line of its description.
struct Listed {
  std::string name;
  std::string first_line;
};
std::vector<Listed> subcommands_in(const std::string& help) {
  std::vector<Listed> listed;
  std::istringstream in(help);
  bool in_section = false;
  for (std::string line; std::getline(in, line);) {
    if (line == "Subcommands:") {
      in_section = true;
      continue;
    }
    if (!in_section) continue;
    if (line.empty()) break;
    if (line.size() > 2 && line.compare(0, 2, "  ") == 0 && line[2] != ' ') {  // not a description's next line
      const std::size_t name_end = line.find(' ', 2);
      const std::size_t text = line.find_first_not_of(' ', name_end);
      listed.push_back({line.substr(2, name_end - 2), text == std::string::npos ? "" : line.substr(text)});
    }
  }
  return listed;
}

std::string first_line(std::string_view text) { return std::string(text.substr(0, text.find('\n'))); }

// The top-level commands `binary --help` must list: its own whole commands, and for the light actseq every other
// binary's whole commands too (hand-over entries), each once, in table order.
std::vector<std::string> expected_top_level(Binary binary) {
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const CommandRow& row : cli::command_table()) {
    const bool listed =
        row.subcommand.empty() && (row.binary == binary || (binary == Binary::light && row.selector.empty()));
    if (listed && seen.insert(std::string(row.group)).second) names.emplace_back(row.group);
  }
  return names;
}

TEST(CliCommands, ActseqHelpListsTheCommandsInTheirOrder) {
  std::vector<std::string> names;
  for (const Listed& l : subcommands_in(output_of(ACTSEQ_BINARY, "--help"))) names.push_back(l.name);
  EXPECT_EQ(names, (std::vector<std::string>{"map", "tracks", "dataset", "raster", "label", "sim", "eval", "baseline",
                                             "train", "predict", "calibrate", "replay"}));
  EXPECT_EQ(names, expected_top_level(Binary::light));
}

TEST(CliCommands, EveryBinaryListsExactlyItsRowsWithTheTablesWords) {
  for (const Binary binary : kBinaries) {
    if (!cli::binary_info(binary).built) continue;
    const std::string help = output_of(binary_path(binary), "--help");
    const std::vector<Listed> listed = subcommands_in(help);
    std::vector<std::string> names;
    for (const Listed& l : listed) names.push_back(l.name);
    EXPECT_EQ(names, expected_top_level(binary)) << cli::binary_info(binary).file << ":\n" << help;
    for (const CommandRow& row : cli::command_table()) {
      if (!row.subcommand.empty()) continue;
      for (const Listed& l : listed) {
        if (l.name == row.group && (row.binary == binary || binary == Binary::light)) {
          EXPECT_EQ(l.first_line, first_line(row.description)) << cli::binary_info(binary).file << " " << row.group;
        }
      }
    }
  }
}

TEST(CliCommands, EverySubcommandRowIsInItsBinarysGroup) {
  for (const CommandRow& row : cli::command_table()) {
    if (row.subcommand.empty() || !cli::binary_info(row.binary).built) continue;
    const std::string help = output_of(binary_path(row.binary), std::string(row.group) + " --help");
    bool found = false;
    for (const Listed& l : subcommands_in(help))
      if (l.name == row.subcommand) {
        found = true;
        EXPECT_EQ(l.first_line, first_line(row.description)) << row.group << " " << row.subcommand;
      }
    EXPECT_TRUE(found) << cli::binary_info(row.binary).file << " " << row.group << " lacks " << row.subcommand << ":\n"
                       << help;
  }
}

// The words that name a row's command on the command line ("dataset build --sumo"), then `tail`.
std::vector<std::string> words_of(const CommandRow& row, const std::string& tail) {
  std::vector<std::string> words{"actseq", std::string(row.group)};
  if (!row.subcommand.empty()) words.emplace_back(row.subcommand);
  if (!row.selector.empty()) words.emplace_back(row.selector);
  if (row.selector == "--model") words.emplace_back("MODEL");  // an option with a value
  if (!tail.empty()) words.push_back(tail);
  return words;
}

const CommandRow* route(std::vector<std::string> words) {
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  return cli::heavy_row_for(static_cast<int>(words.size()), argv.data());
}

// Whether the light actseq has a row with these words (a heavy row without a selector may only repeat it).
bool light_has_words(const CommandRow& row) {
  for (const CommandRow& light : cli::command_table())
    if (light.binary == Binary::light && light.group == row.group && light.subcommand == row.subcommand) return true;
  return false;
}

TEST(CliCommands, TheRouterSendsEachRowToItsBinary) {
  for (const CommandRow& row : cli::command_table()) {
    const CommandRow* routed = route(words_of(row, "--help"));
    const std::string what =
        std::string(row.group) + " " + std::string(row.subcommand) + " " + std::string(row.selector);
    if (row.binary == Binary::light || (row.selector.empty() && light_has_words(row))) {
      EXPECT_EQ(routed, nullptr) << what << " is light, routed to " << cli::binary_info(routed->binary).file;
    } else {
      ASSERT_NE(routed, nullptr) << what;
      EXPECT_EQ(routed->binary, row.binary) << what;
    }
  }
  // An option's value or what follows "--" is not the selector.
  EXPECT_EQ(route({"actseq", "eval", "--data", "d", "--", "--model"}), nullptr);
  EXPECT_EQ(route({"actseq", "dataset", "stats", "--sumo"}), nullptr);
  EXPECT_NE(route({"actseq", "eval", "--data", "d", "--model=m"}), nullptr);
}

TEST(CliCommands, EveryHeavyRowIsHandedOverToItsBinary) {
  for (const CommandRow& row : cli::command_table()) {
    if (!cli::is_handed_over(row) || !cli::binary_info(row.binary).built) continue;
    std::string arguments;
    for (const std::string& w : words_of(row, "--help")) arguments += (arguments.empty() ? "" : " ") + w;
    arguments = arguments.substr(std::string("actseq ").size());
    int through_actseq = -1;
    int direct = -1;
    const std::string handed = without_path(output_of(ACTSEQ_BINARY, arguments, &through_actseq), ACTSEQ_BINARY);
    const std::string heavy = binary_path(row.binary).string();
    EXPECT_EQ(through_actseq, 0) << arguments << ": " << handed;
    EXPECT_EQ(handed, without_path(output_of(heavy, arguments, &direct), heavy)) << arguments;
    EXPECT_EQ(direct, 0) << arguments;
  }
}

// A light actseq without its heavy siblings beside it: every heavy row's words name the row's binary, exit 2.
TEST(CliCommands, EveryHeavyRowNamesItsBinaryWhenItIsMissing) {
  const ScratchDir dir;
  const fs::path alone = dir / "actseq";
  fs::copy_file(ACTSEQ_BINARY, alone);
  for (const CommandRow& row : cli::command_table()) {
    if (!cli::is_handed_over(row)) continue;
    std::string arguments;
    for (const std::string& w : words_of(row, "--out x")) arguments += (arguments.empty() ? "" : " ") + w;
    arguments = arguments.substr(std::string("actseq ").size());
    int exit_code = -1;
    const std::string out = output_of(alone, arguments, &exit_code);
    EXPECT_EQ(exit_code, 2) << arguments << ": " << out;
    EXPECT_EQ(out.rfind("actseq: error: ", 0), 0U) << out;
    EXPECT_NE(out.find(std::string(cli::binary_info(row.binary).file) + ", which"), std::string::npos) << out;
  }
}

}  // namespace
}  // namespace actseq::test
