// Small lane graphs built in code for tests: each drawn as ASCII where it is defined.
#pragma once

#include <string>

#include "actseq/map/lane_graph.hpp"

namespace actseq::test {

// Two 100 m lanes in a row along +x (optionally rotated about the origin by `rotation_rad`):
//
//   (0,0) ===== a ====> (100,0) ===== b ====> (200,0)
map::LaneGraph straight_road(double rotation_rad = 0.0);

// A 3-lane corridor along +x, split at x = 100 so lane changes can go into a successor's neighbour.
// Lane width 3.5 m; left is +y. Ids: a0 a1 a2 (x 0..100), b0 b1 b2 (x 100..200); 0 is the rightmost lane.
//
//   y=7.0   a2 ===============> b2 ===============>
//   y=3.5   a1 ===============> b1 ===============>
//   y=0.0   a0 ===============> b0 ===============>
//           x=0               x=100              x=200
map::LaneGraph three_lane_corridor(double rotation_rad = 0.0);

// A 4-way intersection, right-hand traffic, one lane per direction, the box is |x|,|y| <= 10 m.
// Approaches: W_in (eastbound, y=-1.75), E_in (westbound, y=1.75), S_in (northbound, x=1.75),
// N_in (southbound, x=-1.75); exits W_out, E_out, S_out, N_out (100 m each).
// Inside the box, for each approach: straight, left and right lanes named "<from>><to>",
// e.g. "W>N" (left turn from the west), "W>S" (right), "W>E" (straight); with `with_uturns` also "W>W" etc.
//
//                 N_in | N_out
//                  |   ^
//                  v   |
//   W_out <----  +-------+  <---- E_in
//                |  box  |
//   W_in  ---->  +-------+  ----> E_out
//                  |   ^
//                  v   |
//                S_out | S_in
map::LaneGraph four_way_intersection(bool with_uturns = false, double rotation_rad = 0.0);

}  // namespace actseq::test
