// Start-up settings of the allocator and of OpenBLAS (see process_tuning.hpp); measured on the 2-core VM,
// results/bench_predictor.md "Step 11".
#include "actseq/core/process_tuning.hpp"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <dlfcn.h>
#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>
#endif

#include <algorithm>
#include <cstddef>

namespace actseq {

namespace {

// glibc serves blocks above its mmap threshold (dynamic, 128 kB to 32 MB) with a fresh mmap and hands them back
// with munmap on free, and trims the heap top above 128 kB: every batch's tensors (a 64-sample batch at 64 px is a
// 37 MB input and tens of MB of activations) then cost a page fault per 4 kB page, every time. Measured on one
// cpu.json epoch of 3,200 samples: 867,000 minor page faults and 6.4 s system time before, 58,000 and 1.3 s
// after; training 410 -> 1,175 samples/s, predict 20.6 -> 11.5 s CPU time for 18,031 samples, byte-identical
// weights and predictions. The price: the process keeps its peak heap (the same peak RSS, about 0.5 GB).
constexpr int kKeepBlocksInHeapBelow = 1 << 30;
constexpr int kTrimHeapTopAbove = 1 << 30;
constexpr int kOldGlibcMmapThresholdMax = 32 << 20;
// OpenBLAS's per-thread buffer (Debian's build: 128 MiB and a page, seen in its mmap calls), and what predict and
// train map beside LibTorch at their peak (1.26 GB VmPeak for predict of the cpu model, ~0.6 GB at start-up).
constexpr std::size_t kBlasBufferBytes = (std::size_t{128} << 20) + 4096;
constexpr std::size_t kBatchWorkBytes = std::size_t{256} << 20;

// OpenBLAS (LibTorch's BLAS for the fully connected layers) keeps a worker thread per extra core spinning on
// sched_yield for 2^28 cycles after each call, which is always on between batches: a quarter of predict's CPU
// samples went there, competing with LibTorch's own threads for the 2 cores. 2^4 cycles lets it sleep at once
// (predict 12.7 -> 9.7 s CPU time, byte-identical; fewer OpenBLAS threads would change the sums' order and so
// the numbers). OpenBLAS reads the setting when its threads start, so they are restarted with it. Looked up at
// run time: a binary without OpenBLAS (the light actseq) skips it; a user's OPENBLAS_THREAD_TIMEOUT wins.
void let_idle_blas_threads_sleep() {
#if defined(__GLIBC__)
  using Function = void (*)();
  const auto read_env = reinterpret_cast<Function>(::dlsym(RTLD_DEFAULT, "openblas_read_env"));
  const auto shutdown = reinterpret_cast<Function>(::dlsym(RTLD_DEFAULT, "blas_thread_shutdown_"));
  if (read_env == nullptr || shutdown == nullptr) return;
  if (::setenv("OPENBLAS_THREAD_TIMEOUT", "4", /*overwrite=*/0) != 0) return;
  read_env();
  shutdown();  // the next multi-threaded BLAS call starts the threads again, with the short timeout
#endif
}

}  // namespace

std::optional<std::string> blas_address_space_shortfall() {
#if defined(__GLIBC__)
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return std::nullopt;
  using ThreadCount = int (*)();
  const auto threads = reinterpret_cast<ThreadCount>(::dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  if (threads == nullptr) return std::nullopt;
  const std::size_t buffers = static_cast<std::size_t>(std::max(threads(), 1)) + 1;
  const std::size_t needed = buffers * kBlasBufferBytes + kBatchWorkBytes;
  // A PROT_NONE mapping counts against the limit like any other but touches no memory.
  void* room = ::mmap(nullptr, needed, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (room != MAP_FAILED) {
    ::munmap(room, needed);
    return std::nullopt;
  }
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  return "the address-space limit (ulimit -v " + std::to_string(limit.rlim_cur / 1024) + " KB) leaves less than the " +
         std::to_string(needed / kMiB) + " MiB that OpenBLAS's " + std::to_string(buffers) +
         " buffers and the batch work need beside LibTorch: raise the limit (at least " +
         std::to_string((limit.rlim_cur + needed) / kMiB) + " MiB) or set OPENBLAS_NUM_THREADS lower";
#else
  return std::nullopt;
#endif
}

void tune_process_for_batches() {
#if defined(__GLIBC__)
  // Older glibc (before 2.35) refuses an mmap threshold above HEAP_MAX / 2 (32 MiB on 64 bits): then take that,
  // which still keeps a 64-px batch's tensors in the heap.
  if (::mallopt(M_MMAP_THRESHOLD, kKeepBlocksInHeapBelow) == 0) ::mallopt(M_MMAP_THRESHOLD, kOldGlibcMmapThresholdMax);
  ::mallopt(M_TRIM_THRESHOLD, kTrimHeapTopAbove);
#endif
  let_idle_blas_threads_sleep();
}

}  // namespace actseq
