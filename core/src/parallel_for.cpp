#include "actseq/core/parallel_for.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "actseq/core/error.hpp"

namespace actseq {

void validate_thread_count(unsigned threads, const char* option) {
  if (threads > max_thread_count)
    throw ConfigError(
        fmt::format("{} must be between 0 (all cores) and {}, got {}", option, max_thread_count, threads));
}

unsigned resolve_thread_count(unsigned threads) {
  validate_thread_count(threads);
  return threads != 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
}

void parallel_for(std::size_t count, unsigned threads, const std::function<void(std::size_t)>& task) {
  const std::size_t workers = std::min<std::size_t>(resolve_thread_count(threads), count);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::size_t error_index = std::numeric_limits<std::size_t>::max();
  const auto worker = [&] {
    while (!failed.load(std::memory_order_relaxed)) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count) return;
      try {
        task(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers > 0 ? workers - 1 : 0);
  try {
    for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(worker);
  } catch (const std::system_error& e) {
    // The system refused a thread: stop handing out work, let the started ones finish, then say so.
    failed = true;
    for (std::thread& t : pool) t.join();
    throw ExternalError(fmt::format("cannot start {} worker threads: {}", workers, e.what()));
  }
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace actseq
