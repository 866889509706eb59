#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "actseq/core/error.hpp"
#include "actseq/core/parallel_for.hpp"

namespace actseq {

TEST(ParallelFor, RunsEveryIndexExactlyOnce) {
  for (const unsigned threads : {1u, 2u, 7u, 0u}) {
    std::vector<std::atomic<int>> runs(1000);
    parallel_for(runs.size(), threads, [&](std::size_t i) { ++runs[i]; });
    for (std::size_t i = 0; i < runs.size(); ++i) ASSERT_EQ(runs[i].load(), 1) << "index " << i << ", " << threads;
  }
}

TEST(ParallelFor, NothingToDoIsFine) {
  bool called = false;
  parallel_for(0, 4, [&](std::size_t) { called = true; });
  EXPECT_FALSE(called);
}

TEST(ParallelFor, UsesTheThreadsAskedFor) {
  // Four tasks that wait for each other can only finish when four threads run them at once.
  std::atomic<int> arrived{0};
  std::mutex mutex;
  std::set<std::thread::id> ids;
  parallel_for(4, 4, [&](std::size_t) {
    {
      std::lock_guard lock(mutex);
      ids.insert(std::this_thread::get_id());
    }
    ++arrived;
    while (arrived.load() < 4) std::this_thread::yield();
  });
  EXPECT_EQ(ids.size(), 4u);
}

TEST(ParallelFor, ResultsKeepTheirIndexWhateverThreadRanThem) {
  const auto squares = parallel_transform<std::string>(200, 3, [](std::size_t i) {
    if (i % 3 == 0) std::this_thread::yield();  // shuffle the completion order
    return std::to_string(i * i);
  });
  ASSERT_EQ(squares.size(), 200u);
  for (std::size_t i = 0; i < squares.size(); ++i) EXPECT_EQ(squares[i], std::to_string(i * i));
}

TEST(ParallelFor, TheLowestFailingIndexWinsForAnyThreadCount) {
  for (const unsigned threads : {1u, 2u, 8u}) {
    for (int repeat = 0; repeat < 20; ++repeat) {
      try {
        parallel_for(100, threads, [](std::size_t i) {
          // index 60 fails fast; index 17 fails late: the reported error is still index 17's
          if (i == 17) {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
            throw InputError("task 17 failed");
          }
          if (i == 60 || i == 90) throw std::runtime_error("task " + std::to_string(i) + " failed");
        });
        FAIL() << "no exception with " << threads << " threads";
      } catch (const InputError& e) {
        EXPECT_STREQ(e.what(), "task 17 failed");
      }
    }
  }
}

TEST(ParallelFor, StopsHandingOutWorkAfterAFailure) {
  // One thread runs in order: nothing after the failing index starts.
  std::atomic<std::size_t> started{0};
  EXPECT_THROW(parallel_for(10000, 1,
                            [&](std::size_t i) {
                              ++started;
                              if (i == 5) throw IoError("disk full");
                            }),
               IoError);
  EXPECT_EQ(started.load(), 6u);
  // Two threads: the other worker stops long before the end (its tasks take 1 s in all, the failure microseconds).
  started = 0;
  EXPECT_THROW(parallel_for(10000, 2,
                            [&](std::size_t i) {
                              ++started;
                              if (i == 5) throw IoError("disk full");
                              std::this_thread::sleep_for(std::chrono::microseconds(100));
                            }),
               IoError);
  EXPECT_LT(started.load(), 10000u);
}

TEST(ParallelFor, RejectsAbsurdThreadCounts) {
  EXPECT_NO_THROW(validate_thread_count(0));
  EXPECT_NO_THROW(validate_thread_count(max_thread_count));
  try {
    parallel_for(3, 65537, [](std::size_t) {});
    FAIL() << "65537 threads accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "threads must be between 0 (all cores) and 1024, got 65537");
  }
  try {
    validate_thread_count(2000, "--threads");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "--threads must be between 0 (all cores) and 1024, got 2000");
  }
  EXPECT_GE(resolve_thread_count(0), 1u);
  EXPECT_EQ(resolve_thread_count(3), 3u);
}

}  // namespace actseq
