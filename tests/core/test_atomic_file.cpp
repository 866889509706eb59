#include <gtest/gtest.h>

#include <filesystem>

#include "actseq/core/atomic_file.hpp"
#include "actseq/core/error.hpp"

namespace actseq {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() /
                 ("actseq_atomic_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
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
