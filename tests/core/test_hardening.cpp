// Core hardening helpers: message quoting, output/input collisions, special-file outputs, staged outputs,
// stale temporaries, strict JSON.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/core/file_set.hpp"
#include "actseq/core/io_paths.hpp"
#include "actseq/core/message.hpp"
#include "actseq/core/staged_outputs.hpp"
#include "actseq/core/strict_json.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

std::string message_of(const auto& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// --- quote_for_message / one_line -----------------------------------------------------------------------------

TEST(QuoteForMessage, PlainValueIsQuoted) { EXPECT_EQ(quote_for_message("lanes.x"), "'lanes.x'"); }

TEST(QuoteForMessage, TerminalBytesAreEscaped) {
  EXPECT_EQ(quote_for_message("a\x1b[2Jb\a\r\n\t"), "'a\\x1b[2Jb\\x07\\r\\n\\t'");
  EXPECT_EQ(quote_for_message(std::string("nul\0x", 5)), "'nul\\x00x'");
  EXPECT_EQ(quote_for_message("\x7f"), "'\\x7f'");
}

TEST(QuoteForMessage, Utf8IsKeptButC1ControlsAndBrokenBytesAreEscaped) {
  EXPECT_EQ(quote_for_message("Zürich"), "'Zürich'");
  EXPECT_EQ(quote_for_message("\xc2\x9b"
                              "31m"),
            "'\\xc2\\x9b31m'");  // U+009B, CSI on some terminals
  EXPECT_EQ(quote_for_message("\xff\xc3"), "'\\xff\\xc3'");
}

TEST(QuoteForMessage, LongValueIsCutWithItsSize) {
  const std::string huge(5'000'000, 'x');
  const std::string quoted = quote_for_message(huge);
  EXPECT_EQ(quoted, "'" + std::string(80, 'x') + "'...(5000000 bytes)");
  EXPECT_EQ(quote_for_message(std::string(80, 'y')), "'" + std::string(80, 'y') + "'");
}

TEST(OneLine, NewlinesAndEscapesCannotBreakTheLine) {
  EXPECT_EQ(one_line("bad value 'a\nactseq: error: fake'"), "bad value 'a\\nactseq: error: fake'");
  const std::string cut = one_line(std::string(10'000, 'm'), 100);
  EXPECT_EQ(cut, std::string(100, 'm') + "... (message cut, 10000 bytes)");
}

// --- IoPaths ------------------------------------------------------------------------------------------------

class IoPathsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir / "in");
    std::ofstream(dir / "in" / "tracks.csv") << "x\n";
    std::ofstream(dir / "map.xml") << "<x/>\n";
  }
  ScratchDir dir;
};

TEST_F(IoPathsTest, DistinctPathsPass) {
  IoPaths paths;
  paths.input_file("--map", dir / "map.xml").input_folder("--data", dir / "in");
  paths.output_file("--out", dir / "labels.csv")
      .output_file("--summary", "")
      .output_folder("--plot", dir / "plots", FolderWrite::files_into);
  EXPECT_NO_THROW(paths.check());
}

TEST_F(IoPathsTest, OutputEqualToAnInputIsRefusedNamingBoth) {
  IoPaths paths;
  paths.input_file("--tracks", dir / "in" / "tracks.csv").output_file("--out", dir / "in" / ".." / "in/tracks.csv");
  const std::string what = message_of([&] { paths.check(); });
  EXPECT_NE(what.find("--out"), std::string::npos) << what;
  EXPECT_NE(what.find("--tracks"), std::string::npos) << what;
  EXPECT_NE(what.find("must not replace an input"), std::string::npos) << what;
  EXPECT_THROW(paths.check(), ConfigError);
}

TEST_F(IoPathsTest, SymlinkAndHardLinkToAnInputAreCaught) {
  fs::create_symlink(dir / "map.xml", dir / "link.xml");
  fs::create_hard_link(dir / "map.xml", dir / "hard.xml");
  IoPaths via_symlink;
  via_symlink.input_file("--map", dir / "map.xml").output_file("--out", dir / "link.xml");
  EXPECT_THROW(via_symlink.check(), ConfigError);
  IoPaths via_hard_link;
  via_hard_link.input_file("--map", dir / "map.xml").output_file("--out", dir / "hard.xml");
  EXPECT_THROW(via_hard_link.check(), ConfigError);
}

TEST_F(IoPathsTest, TwoOutputsOnOneFileAreRefused) {
  IoPaths paths;
  paths.output_file("--out", dir / "a.csv").output_file("--summary", dir / "./a.csv");
  const std::string what = message_of([&] { paths.check(); });
  EXPECT_NE(what.find("--out"), std::string::npos);
  EXPECT_NE(what.find("--summary"), std::string::npos);
}

TEST_F(IoPathsTest, OutputInsideAnInputFolderIsRefused) {
  IoPaths paths;
  paths.input_folder("DATASET", dir / "in").output_file("--golden", dir / "in" / "sub" / "manifest.json");
  const std::string what = message_of([&] { paths.check(); });
  EXPECT_NE(what.find("inside the input folder"), std::string::npos) << what;
  IoPaths same_folder;
  same_folder.input_folder("--argoverse", dir / "in").output_folder("--out", dir / "in/", FolderWrite::files_into);
  EXPECT_THROW(same_folder.check(), ConfigError);
}

TEST_F(IoPathsTest, InputInsideAReplacedOutputFolderIsRefused) {
  IoPaths replaced;
  replaced.input_file("--scenario", dir / "in" / "tracks.csv")
      .output_folder("--out", dir / "in", FolderWrite::replaced);
  EXPECT_THROW(replaced.check(), ConfigError);
  IoPaths written_into;
  written_into.input_file("--tracks", dir / "in" / "tracks.csv")
      .output_folder("--plot", dir / "in", FolderWrite::files_into);
  EXPECT_NO_THROW(written_into.check());
}

TEST_F(IoPathsTest, OutputOfTheWrongKindIsRefused) {
  IoPaths folder_as_file;
  folder_as_file.output_file("--out", dir / "in");
  EXPECT_NE(message_of([&] { folder_as_file.check(); }).find("is a folder"), std::string::npos);
  IoPaths file_as_folder;
  file_as_folder.output_folder("--plot", dir / "map.xml", FolderWrite::files_into);
  EXPECT_NE(message_of([&] { file_as_folder.check(); }).find("not a folder"), std::string::npos);
}

// --- special-file outputs -----------------------------------------------------------------------------------

TEST(SpecialOutputs, SymlinkOutputReplacesItsTargetAndStays) {
  const ScratchDir dir;
  std::ofstream(dir / "real.txt") << "old";
  fs::create_symlink("real.txt", dir / "link.txt");
  write_file_atomically(dir / "link.txt", "new");
  EXPECT_TRUE(fs::is_symlink(dir / "link.txt"));
  EXPECT_EQ(read_file(dir / "real.txt"), "new");
}

TEST(SpecialOutputs, DanglingSymlinkCreatesItsTarget) {
  const ScratchDir dir;
  fs::create_symlink(dir / "later.txt", dir / "link.txt");
  write_file_atomically(dir / "link.txt", "made");
  EXPECT_TRUE(fs::is_symlink(dir / "link.txt"));
  EXPECT_EQ(read_file(dir / "later.txt"), "made");
}

TEST(SpecialOutputs, FifoIsWrittenDirectlyAndStaysAFifo) {
  const ScratchDir dir;
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = read_file(fifo); });
  write_file_atomically(fifo, "through the pipe");
  reader.join();
  EXPECT_EQ(received, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fifo));
  for (const auto& entry : fs::directory_iterator(dir.path())) EXPECT_EQ(entry.path(), fifo);  // no temp left
}

TEST(SpecialOutputs, FolderOutputIsAnIoErrorWithTheReason) {
  const ScratchDir dir;
  fs::create_directories(dir / "sub");
  EXPECT_NE(message_of([&] { write_file_atomically(dir / "sub", "x"); }).find("is a folder"), std::string::npos);
  EXPECT_TRUE(fs::is_directory(dir / "sub"));
}

TEST(SpecialOutputs, CannotWriteSaysWhy) {
  const ScratchDir dir;
  std::ofstream(dir / "file") << "x";
  const std::string what = message_of([&] { write_file_atomically(dir / "file" / "below.txt", "x"); });
  EXPECT_EQ(what.rfind("cannot write " + (dir / "file" / "below.txt").string() + ": ", 0), 0u) << what;
  EXPECT_NE(what.find("Not a directory"), std::string::npos) << what;
}

// --- stale temporaries --------------------------------------------------------------------------------------

pid_t dead_pid() {  // a child that has exited and been reaped: its pid names no process (until reused)
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

// The start time /proc gives a process (field 22 of its stat), as the writer records it.
std::uint64_t start_time_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 1));
  std::string field;
  for (int i = 3; i <= 22; ++i) fields >> field;
  return std::stoull(field);
}

TEST(StaleTemporaries, KilledWritersTempsGoLiveOnesStay) {
  const ScratchDir dir;
  // A writer that dies without cleaning up: its file and its staging folder are stale.
  const pid_t writer = ::fork();
  if (writer == 0) {
    std::ofstream(temporary_name_for(dir / "labels.csv")) << "half";
    fs::create_directories(temporary_name_for(dir / "plots"));
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(writer, &status, 0);
  std::size_t left_by_the_writer = 0;
  for (const auto& entry : fs::directory_iterator(dir.path()))
    left_by_the_writer += entry.path().string().find(".tmp.") != std::string::npos;
  ASSERT_EQ(left_by_the_writer, 2u);
  // A live writer's temp (the parent process, started when /proc says), and one of this process.
  const fs::path live =
      detail::temporary_name_for_writer(dir / "other.csv", ::getppid(), start_time_of(::getppid()), 1);
  std::ofstream(live) << "in progress";
  const fs::path own = temporary_name_for(dir / "mine.csv");
  std::ofstream(own) << "in progress";
  write_file_atomically(dir / "labels.csv", "whole");
  std::size_t left = 0;
  for (const auto& entry : fs::directory_iterator(dir.path()))
    left += entry.path().string().find(".tmp.") != std::string::npos;
  EXPECT_EQ(left, 2u);  // the live writers' two
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(own));
  EXPECT_EQ(read_file(dir / "labels.csv"), "whole");
}

TEST(StaleTemporaries, AForkedChildsTemporariesAreItsOwnAndStayWhileItLives) {
  // A child forked without exec (the SUMO run batches) names its temporaries with its own start time: with the
  // parent's, a cleaner would take the live child for a reused pid and delete its files.
  const ScratchDir dir;
  (void)temporary_name_for(dir / "warm");  // this process has named a temporary before the fork
  int to_child[2], from_child[2];
  ASSERT_EQ(::pipe(to_child), 0);
  ASSERT_EQ(::pipe(from_child), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    std::ofstream(temporary_name_for(dir / "child.csv")) << "in progress";
    char byte = 1;
    if (::write(from_child[1], &byte, 1) != 1 || ::read(to_child[0], &byte, 1) != 1) ::_exit(1);
    ::_exit(0);
  }
  char byte = 0;
  ASSERT_EQ(::read(from_child[0], &byte, 1), 1);
  write_file_atomically(dir / "other.csv", "x");  // the first writer into the folder cleans it
  std::size_t temporaries = 0;
  for (const auto& entry : fs::directory_iterator(dir.path()))
    temporaries += entry.path().filename().string().starts_with("child.csv.tmp.");
  EXPECT_EQ(temporaries, 1u);
  ASSERT_EQ(::write(to_child[1], &byte, 1), 1);
  int status = 0;
  ::waitpid(child, &status, 0);
}

TEST(StaleTemporaries, AUsersFilesThatOnlyLookLikeTemporariesAreNeverDeleted) {
  const ScratchDir dir;
  const pid_t dead = dead_pid();
  // The old name form, a wrong tag, a right tag on another base name, a plain name: none is provably ours.
  const std::string proper = detail::temporary_name_for_writer(dir / "a.csv", dead, 5, 0).filename().string();
  const std::vector<std::string> lookalikes = {"labels.csv.tmp." + std::to_string(dead) + ".0",
                                               proper.substr(0, proper.size() - 1) + (proper.back() == '0' ? "1" : "0"),
                                               "b.csv" + proper.substr(proper.find(".tmp.")), "notes.tmp.txt"};
  for (const std::string& name : lookalikes) std::ofstream(dir / name) << "a user's file";
  fs::create_directories(dir / ("results.tmp." + std::to_string(dead) + ".3"));
  write_file_atomically(dir / "labels.csv", "whole");
  for (const std::string& name : lookalikes) EXPECT_TRUE(fs::exists(dir / name)) << name;
  EXPECT_TRUE(fs::exists(dir / ("results.tmp." + std::to_string(dead) + ".3")));
  for (const std::string& name : lookalikes) EXPECT_FALSE(is_temporary_name(name)) << name;
  EXPECT_TRUE(is_temporary_name(proper));
}

TEST(StaleTemporaries, AReusedPidIsNotTakenForTheWriter) {
  // The pid is alive (the parent), but it started at another time than the writer recorded: the writer is gone.
  const ScratchDir dir;
  const pid_t alive = ::getppid();
  const fs::path reused = detail::temporary_name_for_writer(dir / "x.csv", alive, start_time_of(alive) + 1, 0);
  const fs::path same = detail::temporary_name_for_writer(dir / "y.csv", alive, start_time_of(alive), 0);
  std::ofstream(reused) << "of a writer long gone";
  std::ofstream(same) << "of the live writer";
  write_file_atomically(dir / "z.csv", "z");
  EXPECT_FALSE(fs::exists(reused));
  EXPECT_TRUE(fs::exists(same));
}

// --- StagedOutputs ------------------------------------------------------------------------------------------

TEST(StagedOutputsTest, NothingAppearsUntilCommit) {
  const ScratchDir dir;
  std::ofstream(dir / "labels.csv") << "previous";
  {
    StagedOutputs outputs;
    write_file_atomically(outputs.file(dir / "labels.csv"), "new labels");
    const fs::path plots = outputs.folder(dir / "plots");
    write_file_atomically(plots / "0.png", "png");
    // a failure here (the summary, a plot) leaves the old labels and no plots folder
  }
  EXPECT_EQ(read_file(dir / "labels.csv"), "previous");
  EXPECT_FALSE(fs::exists(dir / "plots"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1u);
}

TEST(StagedOutputsTest, CommitMovesFilesAndFolderContents) {
  const ScratchDir dir;
  fs::create_directories(dir / "plots");
  std::ofstream(dir / "plots" / "keep.txt") << "mine";
  StagedOutputs outputs;
  write_file_atomically(outputs.file(dir / "labels.csv"), "labels");
  write_file_atomically(outputs.folder(dir / "plots") / "0.png", "png");
  write_file_atomically(outputs.folder(dir / "new_plots") / "1.png", "png1");
  outputs.commit();
  EXPECT_EQ(read_file(dir / "labels.csv"), "labels");
  EXPECT_EQ(read_file(dir / "plots" / "0.png"), "png");
  EXPECT_EQ(read_file(dir / "plots" / "keep.txt"), "mine");
  EXPECT_EQ(read_file(dir / "new_plots" / "1.png"), "png1");
}

TEST(StagedOutputsTest, SymlinkTargetIsReplacedLinkKept) {
  const ScratchDir dir;
  std::ofstream(dir / "real.csv") << "old";
  fs::create_symlink(dir / "real.csv", dir / "link.csv");
  StagedOutputs outputs;
  write_file_atomically(outputs.file(dir / "link.csv"), "new");
  outputs.commit();
  EXPECT_TRUE(fs::is_symlink(dir / "link.csv"));
  EXPECT_EQ(read_file(dir / "real.csv"), "new");
}

TEST(SwapInFolder, OldFolderIsReplacedWhole) {
  const ScratchDir dir;
  fs::create_directories(dir / "run" / "sumo");
  std::ofstream(dir / "run" / "stale.csv") << "old";
  fs::create_directories(dir / "stage");
  std::ofstream(dir / "stage" / "tracks.csv") << "new";
  swap_in_folder(dir / "stage", dir / "run");
  EXPECT_EQ(read_file(dir / "run" / "tracks.csv"), "new");
  EXPECT_FALSE(fs::exists(dir / "run" / "stale.csv"));
  EXPECT_FALSE(fs::exists(dir / "stage"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1u);
}

// --- strict JSON --------------------------------------------------------------------------------------------

// An epoch's files as one set (#24 class 3; the kills themselves are in test_cli_torch_hardening).
TEST(FileSet, NothingChangesUntilCommitThenTheWholeSet) {
  test::ScratchDir dir("file_set");
  write_file_atomically(dir / "a", "old a");
  write_file_atomically(dir / "b", "old b");
  write_file_atomically(dir / "gone", "old");
  {
    FileSetCommit set(dir.path(), ".set.journal");
    write_file_atomically(set.stage("a"), "new a");
    write_file_atomically(set.stage("b"), "new b");
    set.remove("gone");
    EXPECT_EQ(read_file(dir / "a"), "old a");  // staged only
  }  // abandoned (an exception, a full disk): the temporaries go, the old set stays
  EXPECT_EQ(read_file(dir / "a"), "old a");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 3);
  FileSetCommit set(dir.path(), ".set.journal");
  write_file_atomically(set.stage("a"), "new a");
  write_file_atomically(set.stage("b"), "new b");
  set.remove("gone");
  set.commit();
  EXPECT_EQ(read_file(dir / "a"), "new a");
  EXPECT_EQ(read_file(dir / "b"), "new b");
  EXPECT_FALSE(fs::exists(dir / "gone"));
  EXPECT_FALSE(fs::exists(dir / ".set.journal"));
  EXPECT_FALSE(complete_file_set(dir.path(), ".set.journal"));  // nothing left to finish
}

TEST(FileSet, AJournalLeftByAKillIsFinishedAndAForgedOneRefused) {
  test::ScratchDir dir("file_set_journal");
  write_file_atomically(dir / "a", "old a");
  write_file_atomically(dir / "b", "new b");  // renamed before the kill
  const fs::path staged = temporary_name_for(dir / "a");
  write_file_atomically(staged, "new a");
  const std::string journal = "actseq file set 1\nrename\t" + staged.filename().string() + "\ta\nrename\t" +
                              temporary_name_for(dir / "b").filename().string() + "\tb\nremove\tgone\n";
  write_file_atomically(dir / ".set.journal", journal);
  EXPECT_TRUE(complete_file_set(dir.path(), ".set.journal"));
  EXPECT_EQ(read_file(dir / "a"), "new a");
  EXPECT_EQ(read_file(dir / "b"), "new b");
  EXPECT_FALSE(fs::exists(dir / ".set.journal"));
  for (const std::string forged : {"actseq file set 1\nrename\tx.tmp\t../../etc/passwd\n", "not a journal\n",
                                   "actseq file set 1\nremove\t/etc/passwd\n", "actseq file set 1\nrena"}) {
    write_file_atomically(dir / ".set.journal", forged);
    EXPECT_THROW(complete_file_set(dir.path(), ".set.journal"), InputError) << forged;
  }
}

TEST(StrictJson, ParsesLikeNlohmann) {
  const auto j = parse_json_strict(R"({"a": {"b": 1, "c": [ {"b": 2}, {"b": 3} ]}, "b": 4})", "x.json");
  EXPECT_EQ(j["a"]["c"][1]["b"], 3);
  EXPECT_EQ(j["b"], 4);
  EXPECT_THROW(parse_json_strict("{", "x.json"), nlohmann::json::parse_error);
}

TEST(StrictJson, ANumberBeyondDoubleIsAParseErrorLikeBadSyntax) {
  // Every reader turns parse_error into an InputError naming its file; out_of_range was an internal error (exit 10).
  for (const char* text : {R"({"lanes": {"candidate_radius_m": 1e999}})", "[-1e400]", "123e4567"}) {
    try {
      parse_json_strict(text, "cfg.json");
      ADD_FAILURE() << text;
    } catch (const nlohmann::json::parse_error& e) {
      EXPECT_NE(std::string(e.what()).find("number overflow parsing"), std::string::npos) << e.what();
    }
  }
}

TEST(StrictJson, DuplicateKeyIsAnInputErrorNamingItAndItsObject) {
  const std::string nested = message_of([] { parse_json_strict(R"({"lanes": {"x": 1, "x": 2}})", "cfg.json"); });
  EXPECT_EQ(nested, "cfg.json: duplicate key 'x' in 'lanes' (each key may appear once)");
  const std::string top = message_of([] { parse_json_strict(R"({"seed": 1, "name": "a", "seed": 2})", "s.json"); });
  EXPECT_EQ(top, "s.json: duplicate key 'seed' at the top level (each key may appear once)");
  EXPECT_THROW(parse_json_strict(R"([{"a":1,"a":1}])", "s.json"), InputError);
}

}  // namespace
}  // namespace actseq
