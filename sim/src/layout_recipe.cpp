// Layout families: their names, the keys each one uses with the bounds a range must respect, and their defaults.
#include "actseq/sim/layout_recipe.hpp"

#include <array>
#include <string>

namespace actseq::sim {

namespace {

constexpr std::array family_names{"priority_junction", "signal_junction", "merge_road", "junction_row",
                                  "junction_loop"};

// Keys every family uses (the road itself and its demand).
const std::vector<LayoutKey> road_keys{
    {"lanes", &LayoutRanges::lanes, 1, 4, true},
    {"leg_length_m", &LayoutRanges::leg_length_m, 80, 1000, false},
    {"curve_share", &LayoutRanges::curve_share, 0, 1, false},
    {"curve_offset_m", &LayoutRanges::curve_offset_m, 0, 80, false},
    {"speed_kmh", &LayoutRanges::speed_kmh, 20, 130, false},
    {"entry_vehicles_per_hour", &LayoutRanges::entry_vehicles_per_hour, 1, 3600, false},
};
// Keys of the families made of junctions.
const std::vector<LayoutKey> junction_keys{
    {"angle_jitter_deg", &LayoutRanges::angle_jitter_deg, 0, 40, false},
    {"dedicated_share", &LayoutRanges::dedicated_share, 0, 1, false},
    {"bay_share", &LayoutRanges::bay_share, 0, 1, false},
    {"drop_share", &LayoutRanges::drop_share, 0, 1, false},
};

std::vector<LayoutKey> keys_of(std::vector<LayoutKey> own, bool junctions) {
  own.insert(own.end(), road_keys.begin(), road_keys.end());
  if (junctions) own.insert(own.end(), junction_keys.begin(), junction_keys.end());
  return own;
}

}  // namespace

std::string_view to_string(LayoutFamily family) { return family_names.at(static_cast<std::size_t>(family)); }

std::optional<LayoutFamily> layout_family_from_string(std::string_view name) {
  for (std::size_t i = 0; i < family_names.size(); ++i)
    if (name == family_names[i]) return static_cast<LayoutFamily>(i);
  return std::nullopt;
}

const std::vector<LayoutFamily>& all_layout_families() {
  static const std::vector<LayoutFamily> families{LayoutFamily::priority_junction, LayoutFamily::signal_junction,
                                                  LayoutFamily::merge_road, LayoutFamily::junction_row,
                                                  LayoutFamily::junction_loop};
  return families;
}

const std::vector<LayoutKey>& layout_keys(LayoutFamily family) {
  static const std::vector<LayoutKey> single = keys_of({{"legs", &LayoutRanges::legs, 3, 5, true}}, true);
  static const std::vector<LayoutKey> merge = keys_of({{"events", &LayoutRanges::events, 1, 6, true}}, false);
  static const std::vector<LayoutKey> row = keys_of({{"junctions", &LayoutRanges::junctions, 2, 6, true},
                                                     {"side_roads", &LayoutRanges::side_roads, 1, 2, true},
                                                     {"signal_share", &LayoutRanges::signal_share, 0, 1, false}},
                                                    true);
  // A loop needs three corners.
  static const std::vector<LayoutKey> loop = keys_of({{"junctions", &LayoutRanges::junctions, 3, 6, true},
                                                      {"side_roads", &LayoutRanges::side_roads, 1, 2, true},
                                                      {"signal_share", &LayoutRanges::signal_share, 0, 1, false}},
                                                     true);
  switch (family) {
    case LayoutFamily::priority_junction:
    case LayoutFamily::signal_junction:
      return single;
    case LayoutFamily::merge_road:
      return merge;
    case LayoutFamily::junction_row:
      return row;
    case LayoutFamily::junction_loop:
      return loop;
  }
  return single;
}

LayoutRanges default_layout_ranges(LayoutFamily family) {
  LayoutRanges r;
  switch (family) {
    case LayoutFamily::priority_junction:
      r.lanes = {1, 2};
      r.leg_length_m = {120, 250};
      r.curve_share = {0.4, 0.4};
      r.dedicated_share = {0.3, 0.3};
      r.bay_share = {0.15, 0.15};
      r.drop_share = {0.1, 0.1};
      r.entry_vehicles_per_hour = {200, 350};
      break;
    case LayoutFamily::signal_junction:
      r.lanes = {2, 4};
      r.signal_share = {1, 1};  // what makes the family: not a key
      r.curve_share = {0.25, 0.25};
      r.dedicated_share = {0.7, 0.7};
      r.bay_share = {0.4, 0.4};
      r.drop_share = {0.2, 0.2};
      r.entry_vehicles_per_hour = {300, 500};
      break;
    case LayoutFamily::merge_road:
      r.lanes = {2, 3};
      r.curve_share = {0.5, 0.5};
      r.speed_kmh = {60, 100};
      r.entry_vehicles_per_hour = {300, 700};
      break;
    case LayoutFamily::junction_row:
      r.junctions = {2, 4};
      r.lanes = {1, 3};
      r.signal_share = {0.5, 0.5};
      r.bay_share = {0.3, 0.3};
      r.drop_share = {0.15, 0.15};
      r.entry_vehicles_per_hour = {150, 300};
      break;
    case LayoutFamily::junction_loop:
      r.junctions = {3, 4};
      r.lanes = {1, 3};
      r.leg_length_m = {180, 300};
      r.curve_share = {0.5, 0.5};
      r.signal_share = {0.5, 0.5};
      r.bay_share = {0.3, 0.3};
      r.drop_share = {0.15, 0.15};
      r.entry_vehicles_per_hour = {150, 300};
      break;
  }
  return r;
}

}  // namespace actseq::sim
