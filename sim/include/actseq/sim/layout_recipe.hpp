// The "generated" network kind of a scenario: a named road-layout family and the ranges its layout is drawn from
// per run seed (scenarios/README.md, "Generated layouts"). The generator itself is layout_generator.hpp.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace actseq::sim {

// A closed range a per-run value is drawn from (min == max: fixed).
struct Range {
  double min = 0;
  double max = 0;
};

// Each family is its own scenario (generated_<family>.json), so map keys start with the family's scenario name and
// a study can leave one family out (`train --exclude-maps generated_<family>-`).
enum class LayoutFamily {
  priority_junction,  // one unsignalised junction, 3-5 legs at uneven angles
  signal_junction,    // one signalised junction, 3-5 legs, more lanes, dedicated turn lanes and bays
  merge_road,         // a one-way multi-lane road with on-ramps, off-ramps, lane drops and added lanes
  junction_row,       // 2-4 junctions in a row (an arterial), side roads at uneven angles
  junction_loop,      // 3-4 junctions on a ring road, spokes outwards
};

std::string_view to_string(LayoutFamily family);
std::optional<LayoutFamily> layout_family_from_string(std::string_view name);
const std::vector<LayoutFamily>& all_layout_families();

// Every value is drawn per run from its range: integer ones per junction / road / direction, shares once per run
// (then each junction / approach / exit is drawn against it). A family uses only some keys (layout_keys).
struct LayoutRanges {
  Range junctions{1, 1};            // junctions in the net (row, loop)
  Range legs{3, 5};                 // roads meeting at the single junction
  Range side_roads{1, 2};           // side roads per junction (row, loop): 1 gives a 3-leg, 2 a 4-leg junction
  Range events{2, 4};               // ramps, lane drops and added lanes along the road (merge_road)
  Range lanes{1, 2};                // lanes per direction of a road
  Range angle_jitter_deg{0, 25};    // how far a leg's angle is drawn off the even spread
  Range leg_length_m{150, 300};     // road length between nodes
  Range curve_share{0.3, 0.3};      // probability that a road is curved
  Range curve_offset_m{10, 40};     // sideways offset of a curved road's midpoint from the chord
  Range signal_share{0, 0};         // probability that a junction has traffic lights
  Range dedicated_share{0.5, 0.5};  // probability that a multi-lane approach has dedicated (not shared) turn lanes
  Range bay_share{0, 0};            // probability that an approach gains a turn lane (bay) before the junction
  Range drop_share{0, 0};           // probability that a road leaving a junction loses a lane (forced merge)
  Range speed_kmh{40, 60};
  Range entry_vehicles_per_hour{250, 400};  // demand per entry road, split evenly over the exits it reaches
};

// One settable key: its name in the scenario file, the field and the bounds every range must lie in.
struct LayoutKey {
  std::string_view name;
  Range LayoutRanges::*field;
  double lowest;
  double highest;
  bool integer;
};

// The keys a family uses, in the order scenarios/README.md lists them; any other key is refused.
const std::vector<LayoutKey>& layout_keys(LayoutFamily family);
// The family's defaults: what a scenario that gives only "family" gets.
LayoutRanges default_layout_ranges(LayoutFamily family);

struct LayoutRecipe {
  LayoutFamily family = LayoutFamily::priority_junction;
  LayoutRanges ranges;
};

}  // namespace actseq::sim
