// The light actseq and its heavy siblings: actseq links neither libsumo nor LibTorch, lists the heavy commands in
// its help, and hands them over (execv) to actseq-sim / actseq-torch (eval only with --model), whose help, output
// and exit codes come back.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_runner.hpp"

namespace actseq::test {
namespace {

namespace fs = std::filesystem;

// stdout of a shell command (for ldd and the heavy binaries run directly).
std::string shell_output(const std::string& command) {
  std::string out;
  const std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return out;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe.get())) > 0;) out.append(buffer, n);
  return out;
}

// Runs `binary` (any copy of actseq) with arguments, as run_actseq does for ACTSEQ_BINARY.
CliResult run_binary(const fs::path& binary, const std::string& arguments) {
  const ScratchDir dir;
  std::string command = "'";  // appended piece by piece: GCC 12 warns (-Wrestrict) about "'" + std::string
  command += binary.string();
  command += "' " + arguments + " >'" + (dir / "out").string() + "' 2>'" + (dir / "err").string() + "'";
  const int status = std::system(command.c_str());
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = slurp(dir / "out");
  result.err = slurp(dir / "err");
  return result;
}

// The line of `help` that lists subcommand `name` ("  name   description"), or "" if none.
std::string help_line(const std::string& help, const std::string& name) {
  std::istringstream in(help);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("  " + name + " ", 0) == 0) return line;
  return "";
}

bool mentions_libsumo_or_libtorch(const std::string& ldd_output) {
  return ldd_output.find("libsumo") != std::string::npos || ldd_output.find("libtorch") != std::string::npos ||
         ldd_output.find("libc10") != std::string::npos;
}

TEST(CliHandover, LightBinaryLoadsNeitherLibsumoNorLibtorch) {
  const std::string light = shell_output("ldd '" + std::string(ACTSEQ_BINARY) + "' 2>&1");
  ASSERT_NE(light.find("libc.so"), std::string::npos) << "ldd gave no library list:\n" << light;
  EXPECT_FALSE(mentions_libsumo_or_libtorch(light)) << light;
#ifdef ACTSEQ_TEST_SIM_BINARY  // the check sees them where they are
  EXPECT_NE(shell_output("ldd '" ACTSEQ_TEST_SIM_BINARY "'").find("libsumo"), std::string::npos);
#endif
#ifdef ACTSEQ_TEST_TORCH_BINARY
  EXPECT_NE(shell_output("ldd '" ACTSEQ_TEST_TORCH_BINARY "'").find("libtorch"), std::string::npos);
#endif
}

TEST(CliHandover, HelpListsTheHeavyCommands) {
  const CliResult help = run_actseq("--help");
  ASSERT_EQ(help.exit_code, 0) << help.err;
  for (const char* name : {"sim", "train", "predict"}) EXPECT_NE(help_line(help.out, name), "") << name;
#ifdef ACTSEQ_TEST_SIM_BINARY  // with the heavy binary's own words
  EXPECT_EQ(help_line(help.out, "sim"), help_line(shell_output("'" ACTSEQ_TEST_SIM_BINARY "' --help"), "sim"));
#endif
#ifdef ACTSEQ_TEST_TORCH_BINARY
  const std::string torch_help = shell_output("'" ACTSEQ_TEST_TORCH_BINARY "' --help");
  EXPECT_EQ(help_line(help.out, "train"), help_line(torch_help, "train"));
  EXPECT_EQ(help_line(help.out, "predict"), help_line(torch_help, "predict"));
#endif
}

#ifdef ACTSEQ_TEST_SIM_BINARY
TEST(CliHandover, SimCommandsRunInActseqSim) {
  const CliResult help = run_actseq("sim run --help");
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("--scenario"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--sumo-warnings"), std::string::npos) << help.out;

  const CliResult bad_option = run_actseq("sim run --scenario '" + std::string(TEST_DATA_DIR) + "' --no-such-option");
  EXPECT_EQ(bad_option.exit_code, 2) << bad_option.err;
  ASSERT_EQ(bad_option.err_lines().size(), 1U) << bad_option.err;
  EXPECT_EQ(bad_option.err.rfind("actseq: error: ", 0), 0U) << bad_option.err;

  // A malformed scenario is the heavy binary's exit code 3, not the light one's usage code.
  const ScratchDir dir;
  std::ofstream(dir / "bad.json") << "{";
  const CliResult malformed =
      run_actseq("sim run --scenario '" + (dir / "bad.json").string() + "' --out '" + (dir / "run").string() + "'");
  EXPECT_EQ(malformed.exit_code, 3) << malformed.err;
  EXPECT_NE(malformed.err.find("bad.json"), std::string::npos) << malformed.err;

  // dataset build --sumo is the SUMO half: its options exist only in actseq-sim.
  const CliResult build_help = run_actseq("dataset build --sumo --help");
  EXPECT_EQ(build_help.exit_code, 0) << build_help.err;
  EXPECT_NE(build_help.out.find("--keep-work"), std::string::npos) << build_help.out;
  const CliResult light_build_help = run_actseq("dataset build --help");
  EXPECT_EQ(light_build_help.out.find("--keep-work"), std::string::npos) << light_build_help.out;
  EXPECT_NE(light_build_help.out.find("actseq dataset build --sumo --help"), std::string::npos);
}
#endif

#ifdef ACTSEQ_TEST_TORCH_BINARY
TEST(CliHandover, TrainAndPredictRunInActseqTorch) {
  const CliResult help = run_actseq("train --help");
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("--resume"), std::string::npos) << help.out;

  const CliResult bad_option = run_actseq("train --data x --out y --no-such-option");
  EXPECT_EQ(bad_option.exit_code, 2) << bad_option.err;
  ASSERT_EQ(bad_option.err_lines().size(), 1U) << bad_option.err;
  EXPECT_NE(bad_option.err.find("--no-such-option"), std::string::npos) << bad_option.err;

  // Folders that are not there: whatever actseq-torch answers (3 or 6, not usage), actseq answers the same.
  const ScratchDir dir;
  const std::string arguments = "predict --model '" + (dir / "none").string() + "' --data '" + (dir / "none").string() +
                                "' --out '" + (dir / "p.bin").string() + "'";
  const CliResult through_actseq = run_actseq(arguments);
  const CliResult direct = run_binary(ACTSEQ_TEST_TORCH_BINARY, arguments);
  EXPECT_GT(direct.exit_code, 2) << direct.err;
  EXPECT_EQ(through_actseq.exit_code, direct.exit_code) << through_actseq.err;
  EXPECT_EQ(through_actseq.err, direct.err);

  // eval stays light unless --model; its help is the same text in both binaries, --model included.
  const CliResult light_eval_help = run_actseq("eval --help");
  EXPECT_EQ(light_eval_help.exit_code, 0) << light_eval_help.err;
  EXPECT_NE(light_eval_help.out.find("--model"), std::string::npos) << light_eval_help.out;
  EXPECT_EQ(run_actseq("eval --help --model x").out, light_eval_help.out);
  const std::string eval_arguments = "eval --model '" + (dir / "none").string() + "' --data '" +
                                     (dir / "none").string() + "' --out '" + (dir / "e").string() + "'";
  const CliResult eval_through_actseq = run_actseq(eval_arguments);
  const CliResult eval_direct = run_binary(ACTSEQ_TEST_TORCH_BINARY, eval_arguments);
  EXPECT_GT(eval_direct.exit_code, 2) << eval_direct.err;
  EXPECT_EQ(eval_through_actseq.exit_code, eval_direct.exit_code) << eval_through_actseq.err;
  EXPECT_EQ(eval_through_actseq.err, eval_direct.err);
}
#endif

// A light actseq without its heavy siblings beside it says which binary to build, in one line, exit code 2.
TEST(CliHandover, MissingHeavyBinaryNamesWhatToBuild) {
  const ScratchDir dir;
  const fs::path alone = dir / "actseq";
  fs::copy_file(ACTSEQ_BINARY, alone);
  struct Case {
    const char* arguments;
    const char* binary;
  };
  for (const Case& c :
       {Case{"sim run --help", "actseq-sim"}, Case{"sim check-labeler --help", "actseq-sim"},
        Case{"dataset build --sumo --out x", "actseq-sim"}, Case{"train --help", "actseq-torch"},
        Case{"predict --help", "actseq-torch"}, Case{"eval --model m --out x", "actseq-torch"},
        Case{"eval --data d --model=m --out x", "actseq-torch"}, Case{"replay --help", "actseq-replay"}}) {
    const CliResult r = run_binary(alone, c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << ": " << r.err;
    ASSERT_EQ(r.err_lines().size(), 1U) << c.arguments << ": " << r.err;
    EXPECT_EQ(r.err.rfind("actseq: error: ", 0), 0U) << r.err;
    EXPECT_NE(r.err.find(c.binary), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("build"), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "") << c.arguments;
  }
  EXPECT_FALSE(fs::exists(dir / "x"));
  // The light commands still work on their own, eval without --model among them.
  const CliResult version = run_binary(alone, "--version");
  EXPECT_EQ(version.exit_code, 0) << version.err;
  const CliResult eval_help = run_binary(alone, "eval --help");
  EXPECT_EQ(eval_help.exit_code, 0) << eval_help.err;
  EXPECT_NE(eval_help.out.find("--baseline"), std::string::npos) << eval_help.out;
}

TEST(CliHandover, AHeavyBinaryThatIsTheLightOneIsRefusedNotStartedInALoop) {
  // actseq-torch / actseq-sim replaced by copies of the light actseq: without the check each would execv itself
  // forever. A symlink to actseq is refused the same way (it is the same file).
  const ScratchDir dir;
  fs::copy_file(ACTSEQ_BINARY, dir / "actseq");
  fs::copy_file(ACTSEQ_BINARY, dir / "actseq-torch");
  fs::create_symlink(dir / "actseq", dir / "actseq-sim");
  // Only a build that has the heavy binary hands over (without it the light one names the option to configure).
  std::vector<std::pair<std::string, std::string>> cases;
#ifdef ACTSEQ_TEST_TORCH_BINARY
  cases.emplace_back("train --help", "actseq-torch");
#endif
#ifdef ACTSEQ_TEST_SIM_BINARY
  cases.emplace_back("sim run --help", "actseq-sim");
#endif
  if (cases.empty()) GTEST_SKIP() << "this build has no heavy binary to stand in for";
  for (const auto& [arguments, binary] : cases) {
    const CliResult r = run_binary("timeout", "20 '" + (dir / "actseq").string() + "' " + arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments << ": " << r.err;
    ASSERT_EQ(r.err_lines().size(), 1U) << r.err;
    EXPECT_NE(r.err.find(std::string(binary) + "' is the light actseq"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--target " + std::string(binary)), std::string::npos) << r.err;
  }
  // The stand-in itself still runs the light commands.
  EXPECT_EQ(run_binary(dir / "actseq-torch", "--version").exit_code, 0);
}

// Issue 24 class 6: another program under a heavy binary's name (another actseq binary, a script, /bin/true) was run
// with actseq's argv: actseq-torch as actseq-sim said "The following argument was not expected: sim", a script did
// whatever it does, /bin/true "succeeded" without running anything. The light actseq looks for the heavy binary's
// signature first and names the file and what to build, exit 2.
TEST(CliHandover, AnotherProgramUnderAHeavyBinarysNameIsNamedNotRun) {
#if defined(ACTSEQ_TEST_SIM_BINARY) && defined(ACTSEQ_TEST_TORCH_BINARY)
  const ScratchDir dir;
  fs::copy_file(ACTSEQ_BINARY, dir / "actseq");
  fs::copy_file(ACTSEQ_TEST_TORCH_BINARY, dir / "actseq-sim");  // the wrong heavy binary
  fs::copy_file("/bin/true", dir / "actseq-torch");             // not actseq at all
  {
    std::ofstream script(dir / "actseq-replay");
    script << "#!/bin/sh\necho 'ran the wrong program'\n";
  }
  fs::permissions(dir / "actseq-replay", fs::perms::owner_all);
  for (const auto& [arguments, binary] : std::vector<std::pair<std::string, std::string>>{
           {"sim run --scenario x.json --out o", "actseq-sim"},
           {"train --data d --out o", "actseq-torch"},
           {"replay --scenario x.json --model m --out o", "actseq-replay"}}) {
    const CliResult r = run_binary("timeout", "20 '" + (dir / "actseq").string() + "' " + arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments << ": " << r.err;
    ASSERT_EQ(r.err_lines().size(), 1U) << r.err;
    EXPECT_NE(r.err.find(binary + "' is another program: it holds no " + binary + " signature"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("--target " + binary), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("ran the wrong program"), std::string::npos) << r.out;
  }
  // The real heavy binaries beside the light one carry their signatures: the hand-over goes on as before.
  fs::copy_file(ACTSEQ_TEST_TORCH_BINARY, dir / "actseq-torch", fs::copy_options::overwrite_existing);
  EXPECT_EQ(run_binary(dir / "actseq", "train --help").exit_code, 0);
#else
  GTEST_SKIP() << "needs both heavy binaries";
#endif
}

}  // namespace
}  // namespace actseq::test
