// The hand-over of the SUMO and LibTorch commands from the light actseq to actseq-sim, actseq-torch and
// actseq-replay: the heavy binary replaces this process (execv), so its output, exit code and signal handling are the
// user's directly.
#include "handover.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"

namespace actseq::cli {
namespace {

// Whether argv[first...] holds the option `name` ("--sumo", "--sumo=..."), up to a "--".
bool has_option(int argc, char** argv, int first, std::string_view name) {
  for (int i = first; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") break;  // what follows is a value, not an option
    if (arg == name || (arg.starts_with(name) && arg.substr(name.size()).starts_with('='))) return true;
  }
  return false;
}

bool row_matches(const CommandRow& row, int argc, char** argv) {
  if (argc < 2 || std::string_view(argv[1]) != row.group) return false;
  if (!row.subcommand.empty() && (argc < 3 || std::string_view(argv[2]) != row.subcommand)) return false;
  return row.selector.empty() || has_option(argc, argv, row.subcommand.empty() ? 2 : 3, row.selector);
}

// "sim run", "train", "dataset build --sumo": the command as the user named it, for messages.
std::string command_words(const CommandRow& row, int argc, char** argv) {
  if (!row.selector.empty())
    return row.subcommand.empty() ? fmt::format("{} {}", row.group, row.selector)
                                  : fmt::format("{} {} {}", row.group, row.subcommand, row.selector);
  const std::string_view group = argv[1];
  if (argc < 3 || argv[2][0] == '-' || argv[2][0] == '\0') return std::string(group);
  const std::string_view sub = argv[2];
  const bool plain_word = sub.size() <= 40 && sub.find_first_not_of("abcdefghijklmnopqrstuvwxyz-") == sub.npos;
  return fmt::format("{} {}", group, plain_word ? std::string(sub) : quote_for_message(sub, 40));  // else escaped
}

// Set for the heavy binary a hand-over starts (a flag: only its presence is read; the value names that binary for
// a person looking at the environment). A binary that finds it and would
// hand over again is not the heavy binary it claims to be (a copy of or link to the light actseq), and without the
// marker it would execv itself forever.
constexpr const char* kHandoverMarker = "ACTSEQ_HANDED_OVER_TO";

// Whether the file at `path` holds `needle`, read in 1 MiB pieces (a heavy binary is a few MB); false when it
// cannot be read (execv then says why).
bool file_holds(const std::filesystem::path& path, std::string_view needle) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string window;
  std::vector<char> piece(std::size_t{1} << 20);
  while (in) {
    in.read(piece.data(), static_cast<std::streamsize>(piece.size()));
    window.append(piece.data(), static_cast<std::size_t>(in.gcount()));
    if (window.find(needle) != std::string::npos) return true;
    if (window.size() > needle.size()) window.erase(0, window.size() - needle.size());  // a match across pieces
  }
  return false;
}

[[noreturn]] void exec_heavy(const CommandRow& row, int argc, char** argv) {
  const BinaryInfo& heavy = binary_info(row.binary);
  const std::string what = command_words(row, argc, argv);
  if (!heavy.built)
    throw ConfigError(fmt::format("{}: {} is run by {}, which this build has not; configure with {} and build {}",
                                  heavy.missing_reason, what, heavy.file, heavy.configure_flag, heavy.file));
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error)
    throw ConfigError(fmt::format("{} is run by {}, but /proc/self/exe cannot be read ({}) to find it", what,
                                  heavy.file, error.message()));
  const std::filesystem::path heavy_path = self.parent_path() / heavy.file;
  // The signatures are assembled here, so the light binary's own bytes never hold a heavy one's.
  const std::string signature = fmt::format("{}{}\n", ACTSEQ_SIGNATURE_PREFIX, heavy.file);
  const std::string light_signature = fmt::format("{}{}\n", ACTSEQ_SIGNATURE_PREFIX, "actseq");
  std::error_code exists_error;
  const bool foreign = std::filesystem::exists(heavy_path, exists_error) && !file_holds(heavy_path, signature);
  if (arrived_by_handover() || std::filesystem::equivalent(heavy_path, self, error) ||
      (foreign && file_holds(heavy_path, light_signature)))
    throw ConfigError(
        fmt::format("{} is run by {}, but {} is the light actseq (a copy or a link), which would hand it "
                    "over again; build the real one with `cmake --build BUILD_DIR --target {}`",
                    what, heavy.file, quote_for_message(heavy_path.string()), heavy.file));
  if (foreign)
    throw ConfigError(
        fmt::format("{} is run by {}, but {} is another program: it holds no {} signature (another "
                    "actseq binary, one built before binaries were signed, or something else under "
                    "that name); build it with `cmake --build BUILD_DIR --target {}`",
                    what, heavy.file, quote_for_message(heavy_path.string()), heavy.file, heavy.file));
  ::setenv(kHandoverMarker, std::string(heavy.file).c_str(), 1);
  ::execv(heavy_path.c_str(), argv);  // returns only when it failed
  ::unsetenv(kHandoverMarker);
  const std::string reason = std::error_code(errno, std::generic_category()).message();
  throw ConfigError(
      fmt::format("{} is run by {}, which cannot be started from {} ({}); build it with "
                  "`cmake --build BUILD_DIR --target {}` (building actseq builds it too)",
                  what, heavy.file, quote_for_message(heavy_path.string()), reason, heavy.file));
}

}  // namespace

bool arrived_by_handover() {
  static const bool arrived = [] {
    const bool marked = std::getenv(kHandoverMarker) != nullptr;
    ::unsetenv(kHandoverMarker);  // no child process of this one inherits it
    return marked;
  }();
  return arrived;
}

const CommandRow* heavy_row_for(int argc, char** argv) {
  for (const CommandRow& row : command_table())
    if (is_handed_over(row) && row_matches(row, argc, argv)) return &row;
  return nullptr;
}

void hand_over_heavy_command(int argc, char** argv) {
  if (const CommandRow* row = heavy_row_for(argc, argv)) exec_heavy(*row, argc, argv);
}

void add_handover_entry(CLI::App& app, const CommandRow& row, int argc, char** argv) {
  CLI::App* entry = app.add_subcommand(std::string(row.group), std::string(row.description));
  entry->set_help_flag();  // --help is the heavy binary's
  entry->prefix_command();
  entry->callback([&row, argc, argv] { exec_heavy(row, argc, argv); });
}

}  // namespace actseq::cli
