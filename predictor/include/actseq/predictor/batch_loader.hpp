// Training and inference batches rendered on worker threads ahead of the consumer: samples read from the dataset,
// drawn by the Rasterizer (with the seeded rotation augmentation and, for a spec with the traffic-light layer, the
// dataset's signal states), labels taken from the automatic or the truth labels, in a bounded queue so rendering
// overlaps the network's step.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "actseq/data/dataset.hpp"
#include "actseq/predictor/raster.hpp"

namespace actseq::predictor {

// Labels per sample: the 30 future steps (3 s at 10 Hz).
inline constexpr std::size_t label_steps = 30;

enum class LabelSource { automatic, truth };  // Sample::future_labels or Sample::truth_labels (error if absent)

struct Batch {
  std::size_t size = 0;
  std::vector<float> inputs;         // size * floats_per_sample, samples back to back (Rasterizer::render layout)
  std::vector<std::int64_t> labels;  // size * 30 future steps, the Action's value (0..4)
  std::vector<std::size_t> samples;  // position of each in the split
};

struct LoaderOptions {
  std::size_t batch_size = 64;
  std::size_t workers = 1;
  // Batches rendered ahead, in flight included: at most this many batches exist besides the one the consumer
  // holds (memory: queue_batches * batch_size * floats_per_sample * 4 bytes; 147 MB per 64 samples at 128 px).
  std::size_t queue_batches = 4;
  bool augment = false;           // the paper's random rotation, uniform in +-max_rotation_deg
  double max_rotation_deg = 5.0;  // the paper: +-5 degrees
  std::uint64_t seed = 1;
  LabelSource labels = LabelSource::automatic;
  // The position each order entry's rotation is drawn from, when the order is one rank's share of a larger one (a
  // data-parallel run draws the rotations of the whole order); empty: the entry's own position in the order.
  std::vector<std::size_t> rotation_positions;
  // ConfigError naming the field: batch_size, workers and queue_batches >= 1 (workers <= 256), max_rotation_deg
  // finite in 0..180.
  void validate() const;
};

// The augmentation's rotation of the sample at position k of an order: a pure function of (seed, k), uniform in
// +-max_rotation_deg, in radians (splitmix64 of the two, its top 53 bits as a double).
double augmentation_rotation_rad(std::uint64_t seed, std::size_t position_in_order, double max_rotation_deg);

// Renders batches of `order` (positions in the split, repeats allowed) on worker threads ahead of the consumer, in
// a bounded queue. Batch b holds order[b * batch_size ...], the last one possibly fewer. Batches come out in order
// and are identical whatever the worker count: the rotation of the sample at position k of the order is drawn from
// (seed, k) alone. A worker's error (a bad sample, a missing map, no truth labels) is rethrown by next() when the
// consumer reaches the batch it happened in, and by every next() after it. Positions beyond the split are a
// ConfigError from the constructor. Keeps references to `dataset` and `maps`, which must outlive the loader.
class BatchLoader {
 public:
  BatchLoader(const data::DatasetReader& dataset, std::string split, RasterSpec spec, std::vector<std::size_t> order,
              LoaderOptions options, MapCache& maps);
  ~BatchLoader();  // stops and joins the workers
  BatchLoader(const BatchLoader&) = delete;
  BatchLoader& operator=(const BatchLoader&) = delete;

  // The next batch in order; nullopt after the last.
  std::optional<Batch> next();
  // Hands a batch's buffers back for the workers to fill again (optional, but do it once the batch is consumed):
  // memory touched for the first time is slow (page faults: 0.5-1 s per 147 MB batch on the 2-core VM), memory
  // written before is not (7 ms). Keeps at most queue_batches + 1 spare batches.
  void recycle(Batch batch);
  std::size_t batch_count() const { return batch_count_; }
  double wait_seconds() const;  // total time next() was blocked waiting for a batch
  // Worker time summed over the workers so far: reading samples (DatasetReader::get) and drawing them.
  double read_seconds() const;
  double render_seconds() const;

 private:
  void work();
  // What one worker keeps between batches: its open shards and the map of its last sample.
  struct WorkerState {
    data::ShardStreams shards;
    SampleDrawState draw;
    double read_s = 0;
    double render_s = 0;
  };
  Batch make_batch(std::size_t batch, WorkerState& worker);

  const data::DatasetReader& dataset_;
  std::string split_;
  Rasterizer rasterizer_;
  std::vector<std::size_t> order_;
  LoaderOptions options_;
  MapCache& maps_;
  std::size_t batch_count_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable batch_done_;  // a worker finished a batch (or failed)
  std::condition_variable slot_free_;   // the consumer took a batch, or the loader stops
  std::size_t next_to_claim_ = 0;
  std::size_t next_to_deliver_ = 0;
  std::map<std::size_t, Batch> finished_;
  std::map<std::size_t, std::exception_ptr> failed_;
  std::vector<Batch> spare_;            // recycled batches, their buffers reused by make_batch
  std::exception_ptr delivered_error_;  // once next() has thrown, it throws this again
  bool stopping_ = false;
  double wait_s_ = 0;
  double read_s_ = 0;
  double render_s_ = 0;
  std::vector<std::thread> workers_;
};

}  // namespace actseq::predictor
