#include <gtest/gtest.h>

#include <filesystem>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"
#include "actseq/test/scratch_dir.hpp"

namespace actseq {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  test::ScratchDir dir{"atomic"};
};

TEST_F(AtomicFileTest, UncommittedWriteLeavesNoFile) {
  {
    AtomicFileWriter writer(dir / "out.txt");
    writer.stream() << "half";
  }
  EXPECT_FALSE(fs::exists(dir / "out.txt"));
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST_F(AtomicFileTest, CommitReplacesOldContents) {
  write_file_atomically(dir / "out.txt", "old");
  write_file_atomically(dir / "out.txt", "new");
  EXPECT_EQ(read_file(dir / "out.txt"), "new");
}

TEST_F(AtomicFileTest, MissingFileIsIoError) { EXPECT_THROW(read_file(dir / "missing"), IoError); }

}  // namespace actseq
