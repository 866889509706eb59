// Picture of a lane graph: road surface, intersection shading, centerlines coloured by turn, direction arrows.
#pragma once

#include <string>

#include "actseq/map/lane_graph.hpp"
#include "actseq/render/canvas.hpp"

namespace actseq::render {

// Pixel sizes are for images up to 1000 px; larger ones scale them by render::overlay_scale.
struct LaneGraphStyle {
  Colour road_surface = palette::light_grey;
  Colour straight = palette::dark_grey;
  Colour left_turn = palette::blue;
  Colour right_turn = palette::vermillion;
  Colour uturn = palette::reddish_purple;
  Colour intersection = palette::orange;
  double intersection_opacity = 0.30;  // shading of intersection lanes, drawn at lane width
  int centerline_px = 2;
  bool draw_road_surface = true;  // lanes at their width underneath, when at least 2 px wide
  bool draw_arrows = true;
  double arrow_spacing_px = 90.0;  // distance between direction arrows along a lane
  double arrow_length_px = 9.0;
  bool draw_lane_ids = false;  // external ids at lane midpoints (small maps, debugging)
  bool draw_legend = true;     // skipped on images smaller than 320 x 240 px, where it would hide the map
  std::string legend_title;    // e.g. the map file name; empty: no title row
  bool draw_scale_bar = true;

  void validate() const;  // throws ConfigError
};

// How many lanes were drawn (those whose bounds meet the canvas).
std::size_t draw_lane_graph(Canvas& canvas, const map::LaneGraph& graph, const LaneGraphStyle& style = {});

}  // namespace actseq::render
