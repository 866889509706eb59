// The hand-over of the SUMO and LibTorch commands from the light actseq to actseq-sim and actseq-torch: the heavy
// binary replaces this process (execv), so its output, exit code and signal handling are the user's directly.
#include "handover.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"

namespace actseq::cli {
namespace {

struct HeavyBinary {
  std::string_view file;            // beside the light actseq, and the CMake target that builds it
  bool configured;                  // this build tree has the target (the module it needs is on)
  std::string_view missing_reason;  // why it is not configured
  std::string_view configure_flag;  // what turns it on
};

#ifdef ACTSEQ_HAVE_SIM_BINARY
constexpr bool kSimConfigured = true;
#else
constexpr bool kSimConfigured = false;
#endif
#ifdef ACTSEQ_HAVE_TORCH_BINARY
constexpr bool kTorchConfigured = true;
#else
constexpr bool kTorchConfigured = false;
#endif
#ifdef ACTSEQ_HAVE_REPLAY_BINARY
constexpr bool kReplayConfigured = true;
#else
constexpr bool kReplayConfigured = false;
#endif

constexpr HeavyBinary kSimBinary{"actseq-sim", kSimConfigured,
                                 "this actseq was built without the SUMO harness (ACTSEQ_WITH_SUMO=OFF)",
                                 "-DACTSEQ_WITH_SUMO=ON"};
constexpr HeavyBinary kTorchBinary{"actseq-torch", kTorchConfigured,
                                   "this actseq was built without LibTorch (ACTSEQ_WITH_TORCH=OFF)",
                                   "-DACTSEQ_WITH_TORCH=ON"};
constexpr HeavyBinary kReplayBinary{"actseq-replay", kReplayConfigured,
                                    "this actseq was built without SUMO or LibTorch (replay needs both)",
                                    "-DACTSEQ_WITH_SUMO=ON -DACTSEQ_WITH_TORCH=ON"};

// Whether argv[first...] holds the option `name` ("--sumo", "--sumo=..."), up to a "--".
bool has_option(int argc, char** argv, int first, std::string_view name) {
  for (int i = first; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") break;  // what follows is a value, not an option
    if (arg == name || (arg.starts_with(name) && arg.substr(name.size()).starts_with('='))) return true;
  }
  return false;
}

// The heavy binary that runs argv's command, or null for a light command.
const HeavyBinary* heavy_binary_for(int argc, char** argv) {
  if (argc < 2) return nullptr;
  const std::string_view group = argv[1];
  if (group == "sim") return &kSimBinary;
  if (group == "train" || group == "predict") return &kTorchBinary;
  if (group == "replay") return &kReplayBinary;
  if (group == "eval" && has_option(argc, argv, 2, "--model")) return &kTorchBinary;
  if (group == "dataset" && argc >= 3 && std::string_view(argv[2]) == "build" && has_option(argc, argv, 3, "--sumo"))
    return &kSimBinary;
  return nullptr;
}

// "sim run", "train", "dataset build --sumo": the command as the user named it, for messages.
std::string command_words(int argc, char** argv) {
  const std::string_view group = argv[1];
  if (group == "dataset") return "dataset build --sumo";
  if (group == "eval") return "eval --model";
  if (argc < 3 || argv[2][0] == '-' || argv[2][0] == '\0') return std::string(group);
  const std::string_view sub = argv[2];
  const bool plain_word = sub.size() <= 40 && sub.find_first_not_of("abcdefghijklmnopqrstuvwxyz-") == sub.npos;
  return fmt::format("{} {}", group, plain_word ? std::string(sub) : quote_for_message(sub, 40));  // else escaped
}

[[noreturn]] void exec_heavy(const HeavyBinary& heavy, int argc, char** argv) {
  const std::string what = command_words(argc, argv);
  if (!heavy.configured)
    throw ConfigError(fmt::format("{}: {} is run by {}, which this build has not; configure with {} and build {}",
                                  heavy.missing_reason, what, heavy.file, heavy.configure_flag, heavy.file));
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error)
    throw ConfigError(fmt::format("{} is run by {}, but /proc/self/exe cannot be read ({}) to find it", what,
                                  heavy.file, error.message()));
  const std::filesystem::path heavy_path = self.parent_path() / heavy.file;
  ::execv(heavy_path.c_str(), argv);  // returns only when it failed
  const std::string reason = std::error_code(errno, std::generic_category()).message();
  throw ConfigError(
      fmt::format("{} is run by {}, which cannot be started from {} ({}); build it with "
                  "`cmake --build BUILD_DIR --target {}` (building actseq builds it too)",
                  what, heavy.file, quote_for_message(heavy_path.string()), reason, heavy.file));
}

// An entry of `actseq --help` whose arguments all belong to the heavy binary (its help included).
void add_handover_entry(CLI::App& app, const char* name, const char* description, const HeavyBinary& heavy, int argc,
                        char** argv) {
  CLI::App* entry = app.add_subcommand(name, description);
  entry->set_help_flag();  // --help is the heavy binary's
  entry->prefix_command();
  entry->callback([&heavy, argc, argv] { exec_heavy(heavy, argc, argv); });
}

}  // namespace

void hand_over_heavy_command(int argc, char** argv) {
  if (const HeavyBinary* heavy = heavy_binary_for(argc, argv)) exec_heavy(*heavy, argc, argv);
}

void register_sim_handover(CLI::App& app, int argc, char** argv) {
  add_handover_entry(app, "sim", kSimDescription, kSimBinary, argc, argv);
}

void register_torch_handover(CLI::App& app, int argc, char** argv) {
  add_handover_entry(app, "train", kTrainDescription, kTorchBinary, argc, argv);
  add_handover_entry(app, "predict", kPredictDescription, kTorchBinary, argc, argv);
}

void register_replay_handover(CLI::App& app, int argc, char** argv) {
  add_handover_entry(app, "replay", kReplayDescription, kReplayBinary, argc, argv);
}

}  // namespace actseq::cli
