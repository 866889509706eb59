// Worker threads that read and draw batches ahead of the consumer, delivered in order (see batch_loader.hpp).
#include "actseq/predictor/batch_loader.hpp"

#include <fmt/format.h>
#ifdef __linux__
#include <sys/mman.h>
#endif

#include <chrono>
#include <cmath>
#include <numbers>

#include "actseq/core/error.hpp"

namespace actseq::predictor {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Steele, Lea, Flood 2014 (SplitMix64): a fixed, well-mixed hash of 64 bits.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Fresh memory costs a page fault per page on first touch; in 2 MB pages a batch takes 512 times fewer (on the
// 2-core VM 147 MB went from 0.5-1 s to about 15 ms). Advice only: where the kernel says no, nothing changes.
void advise_huge_pages(void* data, std::size_t bytes) {
#ifdef __linux__
  constexpr std::size_t kHugePage = 2U << 20U;
  const std::size_t misalignment = reinterpret_cast<std::uintptr_t>(data) % kHugePage;
  const std::size_t skip = misalignment == 0 ? 0 : kHugePage - misalignment;
  if (bytes <= skip) return;
  const std::size_t length = (bytes - skip) / kHugePage * kHugePage;
  if (length > 0) ::madvise(static_cast<char*>(data) + skip, length, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

const std::vector<data::Action>& labels_of(const data::Sample& sample, LabelSource source) {
  if (source == LabelSource::automatic) return sample.future_labels;
  if (!sample.truth_labels)
    throw InputError(
        fmt::format("sample {} has no truth labels (only SUMO datasets have simulator ground truth; "
                    "use the automatic labels)",
                    data::sample_id(sample)));
  return *sample.truth_labels;
}

}  // namespace

void LoaderOptions::validate() const {
  if (batch_size < 1) throw ConfigError("loader.batch_size must be >= 1");
  if (workers < 1 || workers > 256)
    throw ConfigError(fmt::format("loader.workers must be in 1..256 (got {})", workers));
  if (queue_batches < 1) throw ConfigError("loader.queue_batches must be >= 1");
  if (!std::isfinite(max_rotation_deg) || max_rotation_deg < 0 || max_rotation_deg > 180)
    throw ConfigError(fmt::format("loader.max_rotation_deg must be in 0..180 (got {})", max_rotation_deg));
}

double augmentation_rotation_rad(std::uint64_t seed, std::size_t position_in_order, double max_rotation_deg) {
  const std::uint64_t bits = splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(position_in_order)));
  const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;  // [0, 1)
  return (2 * u - 1) * max_rotation_deg * std::numbers::pi / 180;
}

BatchLoader::BatchLoader(const data::DatasetReader& dataset, std::string split, RasterSpec spec,
                         std::vector<std::size_t> order, LoaderOptions options, MapCache& maps)
    : dataset_(dataset),
      split_(std::move(split)),
      rasterizer_(spec),
      order_(std::move(order)),
      options_(std::move(options)),
      maps_(maps) {
  options_.validate();
  const std::size_t split_size = dataset_.size(split_);  // ConfigError naming the splits if unknown
  for (std::size_t k = 0; k < order_.size(); ++k)
    if (order_[k] >= split_size)
      throw ConfigError(fmt::format("loader order entry {} is sample {}, but split '{}' has {} samples (0..{})", k,
                                    order_[k], split_, split_size, split_size == 0 ? 0 : split_size - 1));
  if (!options_.rotation_positions.empty() && options_.rotation_positions.size() != order_.size())
    throw ConfigError(fmt::format("loader.rotation_positions has {} entries for an order of {}",
                                  options_.rotation_positions.size(), order_.size()));
  batch_count_ = (order_.size() + options_.batch_size - 1) / options_.batch_size;
  const std::size_t workers = std::min(options_.workers, std::max<std::size_t>(1, batch_count_));
  workers_.reserve(workers);
  for (std::size_t w = 0; w < workers; ++w) workers_.emplace_back([this] { work(); });
}

BatchLoader::~BatchLoader() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  slot_free_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

Batch BatchLoader::make_batch(std::size_t batch, WorkerState& worker) {
  const std::size_t begin = batch * options_.batch_size;
  const std::size_t end = std::min(order_.size(), begin + options_.batch_size);
  const std::size_t floats = rasterizer_.spec().floats_per_sample();
  Batch out;
  {
    const std::lock_guard lock(mutex_);
    if (!spare_.empty()) {
      out = std::move(spare_.back());
      spare_.pop_back();
    }
  }
  out.size = end - begin;
  if (out.inputs.capacity() < out.size * floats) {
    out.inputs.clear();
    out.inputs.reserve(out.size * floats);
    advise_huge_pages(out.inputs.data(), out.size * floats * sizeof(float));
  }
  out.inputs.resize(out.size * floats);  // render writes every float: old values need no clearing
  out.labels.clear();
  out.labels.reserve(out.size * label_steps);
  out.samples.assign(order_.begin() + static_cast<std::ptrdiff_t>(begin),
                     order_.begin() + static_cast<std::ptrdiff_t>(end));
  for (std::size_t k = begin; k < end; ++k) {
    const Clock::time_point read_start = Clock::now();
    const data::Sample sample = dataset_.get(split_, order_[k], worker.shards);
    const std::vector<data::Action>& labels = labels_of(sample, options_.labels);
    if (labels.size() != label_steps)
      throw InputError(fmt::format("sample {} has {} future labels, the predictor needs {}", data::sample_id(sample),
                                   labels.size(), label_steps));
    for (const data::Action action : labels) out.labels.push_back(static_cast<std::int64_t>(action));
    const Clock::time_point render_start = Clock::now();
    worker.read_s += std::chrono::duration<double>(render_start - read_start).count();
    const double rotation =
        options_.augment ? augmentation_rotation_rad(
                               options_.seed, options_.rotation_positions.empty() ? k : options_.rotation_positions[k],
                               options_.max_rotation_deg)
                         : 0.0;
    // The map lookup and signal states count as drawing time (cheap: the map is cached per worker).
    draw_sample(rasterizer_, maps_, sample, rotation,
                std::span<float>(out.inputs).subspan((k - begin) * floats, floats), worker.draw);
    worker.render_s += seconds_since(render_start);
  }
  return out;
}

void BatchLoader::work() {
  WorkerState worker;
  for (;;) {
    std::size_t batch = 0;
    {
      std::unique_lock lock(mutex_);
      slot_free_.wait(lock, [this] {
        return stopping_ || next_to_claim_ >= batch_count_ ||
               next_to_claim_ < next_to_deliver_ + options_.queue_batches;
      });
      if (stopping_ || next_to_claim_ >= batch_count_) return;
      batch = next_to_claim_++;
    }
    worker.read_s = 0;
    worker.render_s = 0;
    std::optional<Batch> result;
    std::exception_ptr error;
    try {
      result = make_batch(batch, worker);
    } catch (...) {
      error = std::current_exception();
    }
    {
      const std::lock_guard lock(mutex_);
      read_s_ += worker.read_s;
      render_s_ += worker.render_s;
      if (error)
        failed_.emplace(batch, error);
      else
        finished_.emplace(batch, std::move(*result));
    }
    batch_done_.notify_all();
  }
}

std::optional<Batch> BatchLoader::next() {
  std::unique_lock lock(mutex_);
  if (delivered_error_) std::rethrow_exception(delivered_error_);
  if (next_to_deliver_ >= batch_count_) return std::nullopt;
  const std::size_t wanted = next_to_deliver_;
  const Clock::time_point wait_start = Clock::now();
  batch_done_.wait(lock, [&] { return finished_.contains(wanted) || failed_.contains(wanted); });
  wait_s_ += seconds_since(wait_start);
  if (const auto failure = failed_.find(wanted); failure != failed_.end()) {
    delivered_error_ = failure->second;
    stopping_ = true;  // nothing after a failed batch is delivered: let the workers go
    lock.unlock();
    slot_free_.notify_all();
    std::rethrow_exception(delivered_error_);
  }
  auto node = finished_.extract(wanted);
  ++next_to_deliver_;
  lock.unlock();
  slot_free_.notify_all();
  return std::move(node.mapped());
}

void BatchLoader::recycle(Batch batch) {
  const std::lock_guard lock(mutex_);
  if (spare_.size() <= options_.queue_batches) spare_.push_back(std::move(batch));
}

double BatchLoader::wait_seconds() const {
  const std::lock_guard lock(mutex_);
  return wait_s_;
}

double BatchLoader::read_seconds() const {
  const std::lock_guard lock(mutex_);
  return read_s_;
}

double BatchLoader::render_seconds() const {
  const std::lock_guard lock(mutex_);
  return render_s_;
}

}  // namespace actseq::predictor
