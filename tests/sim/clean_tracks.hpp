// Noise-free tracks for the recording-model tests (driver behaviour, online recording): a car driving a lane route
// at constant speed, 10 Hz, with the truth lane of each sample.
#pragma once

#include <string>
#include <vector>

#include "actseq/data/track.hpp"
#include "actseq/map/geometry.hpp"
#include "actseq/map/lane_graph.hpp"
#include "actseq/sim/driver_behaviour.hpp"

namespace actseq::test {

struct CleanTrack {
  data::Track track;
  sim::TrackLanes lanes;
};

// A clean track driving the lanes `route` (external ids) from their start at `speed_mps`, from time `t0_s`.
inline CleanTrack drive_route(const map::LaneGraph& graph, const std::string& id, const std::vector<std::string>& route,
                              double speed_mps, double t0_s = 0.0) {
  CleanTrack out;
  out.track.id = id;
  double t = t0_s;
  for (const std::string& lane_id : route) {
    const map::LaneIndex index = *graph.find(lane_id);
    const map::Lane& lane = graph.lane(index);
    for (double s = 0; s < lane.length_m(); s += speed_mps * 0.1, t += 0.1) {
      const geometry::Point p = geometry::point_at(lane.centerline, lane.arc_length_m, s);
      out.track.samples.push_back({t, p.x(), p.y()});
      out.lanes.push_back(index);
    }
  }
  return out;
}

}  // namespace actseq::test
