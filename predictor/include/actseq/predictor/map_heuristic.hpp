// The map heuristic baseline: per-step action probabilities from the target's smoothed state at t0 and the lane
// graph, no learning, in the manner of production stacks (Autoware's map_based_prediction: lane follow against
// lane change from the lateral offset to the lane centre and the lateral velocity; turns from the lane sequence
// ahead). It shows what the network adds over a good rule.
//
// Per sample:
// 1. Current lane: among lanes within lane_search_radius_m of the target at t0 whose direction is within
//    max_heading_difference_rad of its heading (target_heading_rad with the lanes: a standing car takes the nearest
//    lane's direction), the one minimising |lateral offset| +
//    heading_weight_m_per_rad x |heading difference| (equal costs: the lower lane index).
// 2. Lateral velocity v_lat (positive to the left) = the mean over the last lateral_velocity_steps observed steps of
//    the smoothed velocity projected on the lane's left normal; offset d likewise positive to the left.
//    p(lane change) rises linearly from 0 at min_lateral_speed_mps to 1 at certain_lateral_speed_mps. Moving away
//    from the centre line, it is a change starting towards the neighbour on that side (none there: no change,
//    in-lane wander), lasting until the neighbour's centre is reached: (width - |d|) / |v_lat|. Moving towards the
//    centre, it is a change into this lane finishing (only if the lane it came from exists), until |d| / |v_lat|.
//    Both are capped at max_lane_change_s.
// 3. Lane following: along-track travel x(t) = v t + a t^2 / 2 (speed and acceleration from the last
//    acceleration_window_steps observed steps, never reversing); the label at step t is the turn of the lane the
//    target is on after x(t) (left: tl, right: tr, else c), following successors; at a fork every successor is
//    equally likely (the heuristic cannot know the route); at a dead end the last lane's label holds.
// 4. Mixture: (1 - p) x following the current lane + p x (the lane change until it ends, then following the lane it
//    ends on); then every class gets class_floor: out = (1 - 5 floor) x mixture + floor.
// No lane near the target: cruise at every step (with the floor).
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>

#include "actseq/data/dataset.hpp"
#include "actseq/data/sample.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/predictor/baselines.hpp"

namespace actseq::predictor {

class MapCache;  // raster.hpp

struct MapHeuristicParams {
  double lane_search_radius_m = 4.0;
  double max_heading_difference_rad = 0.7854;  // 45 degrees
  double heading_weight_m_per_rad = 2.0;
  std::size_t lateral_velocity_steps = 3;
  double min_lateral_speed_mps = 0.25;      // below: no lane change (drivers wander inside their lane)
  double certain_lateral_speed_mps = 0.75;  // at or above: a lane change for sure
  double max_lane_change_s = 6.0;
  std::size_t acceleration_window_steps = 5;
  double class_floor = 0.01;
  std::size_t max_lane_depth = 16;  // lanes followed ahead along one path
  void validate() const;            // ConfigError naming the parameter
};

// The rule above on one lane graph: writes steps x 5 probabilities for steps of step_s after t0.
void map_heuristic_predict(const data::Sample& sample, const map::LaneGraph& lanes, const MapHeuristicParams& params,
                           double step_s, std::span<float> out);

// The rule as a baseline over a dataset: each sample on the lane graph of its map_key (read once per key).
class MapHeuristicBaseline final : public SamplePredictor {
 public:
  // `dataset` must outlive the baseline (its maps are read on first use).
  explicit MapHeuristicBaseline(const data::DatasetReader& dataset, MapHeuristicParams params = {});
  ~MapHeuristicBaseline() override;

  std::string name() const override { return "map"; }
  std::size_t steps() const override { return steps_; }
  void predict(const data::Sample& sample, std::span<float> out) const override;

 private:
  MapHeuristicParams params_;
  std::size_t steps_;
  double step_s_;
  std::unique_ptr<MapCache> maps_;
};

}  // namespace actseq::predictor
