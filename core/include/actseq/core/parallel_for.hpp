// The one thread pool of actseq: runs N independent tasks on T threads and keeps the first error.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

namespace actseq {

// The most threads a caller may ask for; more is a ConfigError (a typo like 65537 should not spawn 65537 threads).
inline constexpr unsigned max_thread_count = 1024;

// Throws ConfigError naming `option` (e.g. "--threads") when `threads` is above max_thread_count; 0 is valid.
void validate_thread_count(unsigned threads, const char* option = "threads");

// 0 -> all cores (std::thread::hardware_concurrency, at least 1); otherwise `threads` itself, after validation.
unsigned resolve_thread_count(unsigned threads);

// Runs task(i) for every i in [0, count) on up to `threads` threads (0 = all cores; the calling thread is one of
// them). Indices are handed out in increasing order. Once a task throws, no further index starts; tasks already
// running finish. Then the exception of the LOWEST failing index is rethrown: every index below the first failure
// seen had already started, so with tasks whose failures do not depend on timing the error is the same for any
// thread count (and is the one a plain sequential loop would throw).
// Throws ConfigError for threads > max_thread_count.
void parallel_for(std::size_t count, unsigned threads, const std::function<void(std::size_t)>& task);

// parallel_for that keeps each task's result at its index: the output order never depends on the threads.
template <typename Result, typename Task>
std::vector<Result> parallel_transform(std::size_t count, unsigned threads, Task&& task) {
  std::vector<std::optional<Result>> slots(count);
  parallel_for(count, threads, [&](std::size_t i) { slots[i].emplace(task(i)); });
  std::vector<Result> results;
  results.reserve(count);
  for (std::optional<Result>& slot : slots) results.push_back(std::move(*slot));
  return results;
}

}  // namespace actseq
