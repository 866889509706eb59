// actseq map info | map render: what a map file holds, and a picture of its lane graph.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"
#include "actseq/core/parse.hpp"
#include "actseq/map/map_summary.hpp"
#include "actseq/map/readers.hpp"
#include "actseq/render/map_picture.hpp"
#include "commands.hpp"

namespace actseq::cli {

namespace {

constexpr std::size_t kProblemsListed = 10;  // text output; --json lists them all

void print_text(const std::filesystem::path& path, const map::MapSummary& s) {
  fmt::print("map:                {}\n", path.string());
  fmt::print("format:             {}\n", map::to_string(s.format));
  fmt::print("city:               {}\n", s.city.empty() ? "(not in the file name)" : s.city);
  fmt::print("lanes:              {}\n", s.lanes);
  fmt::print("intersection lanes: {} ({} with traffic control)\n", s.intersection_lanes, s.traffic_control_lanes);
  fmt::print("turn lanes:         {} left, {} right, {} u-turn\n", s.turn_left, s.turn_right, s.turn_uturn);
  fmt::print("links:              {} successor, {} neighbour\n", s.successor_links, s.neighbour_links);
  fmt::print("total lane length:  {:.1f} m ({:.2f} km)\n", s.total_length_m, s.total_length_m / 1000.0);
  if (s.bounds.empty()) {
    fmt::print("bounding box:       (empty)\n");
  } else {
    const geometry::Point size = s.bounds.max - s.bounds.min;
    fmt::print("bounding box:       x {:.2f} .. {:.2f}, y {:.2f} .. {:.2f} ({:.1f} x {:.1f} m)\n", s.bounds.min.x(),
               s.bounds.max.x(), s.bounds.min.y(), s.bounds.max.y(), size.x(), size.y());
  }
  if (s.problems.empty()) {
    fmt::print("validation:         no problems\n");
    return;
  }
  fmt::print("validation:         {} problem{}{}\n", s.problems.size(), s.problems.size() == 1 ? "" : "s",
             s.problems.size() > kProblemsListed ? fmt::format(" (first {} listed)", kProblemsListed) : "");
  for (std::size_t i = 0; i < s.problems.size() && i < kProblemsListed; ++i) fmt::print("  - {}\n", s.problems[i]);
}

nlohmann::json to_json(const std::filesystem::path& path, const map::MapSummary& s) {
  nlohmann::json bbox = nlohmann::json::array();
  if (!s.bounds.empty()) bbox = {s.bounds.min.x(), s.bounds.min.y(), s.bounds.max.x(), s.bounds.max.y()};
  return {{"map", path.string()},
          {"format", map::to_string(s.format)},
          {"city", s.city},
          {"lanes", s.lanes},
          {"intersection_lanes", s.intersection_lanes},
          {"traffic_control_lanes", s.traffic_control_lanes},
          {"turn_left", s.turn_left},
          {"turn_right", s.turn_right},
          {"turn_uturn", s.turn_uturn},
          {"successor_links", s.successor_links},
          {"neighbour_links", s.neighbour_links},
          {"total_length_m", s.total_length_m},
          {"bbox", bbox},
          {"problem_count", s.problems.size()},
          {"problems", s.problems}};
}

struct InfoOptions {
  std::string map_path;
  bool json = false;
};

void run_info(const InfoOptions& options) {
  const map::LoadedMap loaded = map::read_map(options.map_path);
  const map::MapSummary summary = map::summarize_map(loaded);
  if (options.json)
    std::cout << to_json(options.map_path, summary).dump(2) << "\n";
  else
    print_text(options.map_path, summary);
}

struct RenderOptions {
  std::string map_path;
  std::string out_path;
  std::string bbox;  // "x0,y0,x1,y1", empty: the whole map
  std::optional<double> pixels_per_metre;
  int max_side_px = 2000;
  bool lane_ids = false;
};

geometry::BoundingBox parse_bbox(const std::string& text) {
  const auto fail = [&](const std::string& why) {
    throw ConfigError(fmt::format("--bbox {}: {} (expected x0,y0,x1,y1 in map metres, x0 < x1, y0 < y1)",
                                  quote_for_message(text), why));
  };
  std::vector<double> values;
  std::string_view rest = text;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view field = rest.substr(0, comma);
    const std::optional<double> value = parse_finite_double(field);
    if (!value) fail(fmt::format("{} is not a finite number", quote_for_message(field)));
    values.push_back(*value);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (values.size() != 4) fail(fmt::format("{} numbers", values.size()));
  if (!(values[0] < values[2] && values[1] < values[3])) fail("empty box");
  geometry::BoundingBox box;
  box.extend(geometry::Point(values[0], values[1]));
  box.extend(geometry::Point(values[2], values[3]));
  return box;
}

void run_render(const RenderOptions& options) {
  render::MapPictureRequest request;
  request.map = options.map_path;
  request.out = options.out_path;
  if (!options.bbox.empty()) request.area = parse_bbox(options.bbox);
  request.pixels_per_metre = options.pixels_per_metre;
  request.max_side_px = options.max_side_px;
  request.lane_ids = options.lane_ids;
  const render::MapPicture picture = render::draw_map_file(request);
  fmt::print("wrote {} ({} x {} px, {:.3g} m per px, {} of {} lanes in view)\n", options.out_path, picture.width_px,
             picture.height_px, picture.metres_per_pixel, picture.lanes_drawn, picture.lanes);
  if (picture.lanes_drawn == 0)
    fmt::print(stderr, "actseq: warning: no lane of {} lies in the requested box\n", options.map_path);
}

}  // namespace

void register_map_commands(CLI::App& map_group) {
  CLI::App* group = &map_group;
  group->require_subcommand(1);

  auto info = std::make_shared<InfoOptions>();
  CLI::App* info_cmd = group->add_subcommand(
      "info",
      "Summarise a map: format, lane counts (intersection, left/right/u-turn), total lane length,\n"
      "bounding box, and the problems the lane graph validation finds (asymmetric neighbours,\n"
      "successors far from a lane's end, references dropped while reading).");
  info_cmd
      ->add_option("MAP", info->map_path,
                   "Map file (.net.xml, Argoverse 1 vector map XML, Argoverse 2 log map "
                   "JSON)")
      ->required();
  info_cmd->add_flag("--json", info->json,
                     "Print one JSON object (keys: format, city, lanes, intersection_lanes, turn_left, turn_right, "
                     "turn_uturn, total_length_m, bbox [x0,y0,x1,y1], problems, ...) instead of text");
  info_cmd->footer(
      "Examples:\n  actseq map info pruned_argoverse_PIT_10314_vector_map.xml\n"
      "  actseq map info scenarios/corridor/net.net.xml --json");
  info_cmd->callback([info] { run_info(*info); });

  auto render = std::make_shared<RenderOptions>();
  CLI::App* render_cmd = group->add_subcommand(
      "render",
      "Draw the lane graph as a PNG: road surface, centerlines with direction arrows, left turns\n"
      "blue, right turns vermillion, u-turns purple, intersection lanes shaded orange, legend, scale bar.");
  render_cmd->add_option("MAP", render->map_path, "Map file (any supported format)")->required();
  render_cmd->add_option("--out,-o", render->out_path, "PNG file to write (atomically)")->required();
  render_cmd->add_option("--bbox", render->bbox, "Area to draw, x0,y0,x1,y1 in map metres (default: the whole map)");
  render_cmd->add_option("--px-per-m", render->pixels_per_metre,
                         "Resolution in pixels per metre, at most 1000 (default: fit the longest side to --max-side)");
  render_cmd
      ->add_option("--max-side", render->max_side_px,
                   "Longest image side in pixels when --px-per-m is not given (100 .. 16384)")
      ->default_val(2000);
  render_cmd->add_flag("--lane-ids", render->lane_ids, "Write each lane's id at its midpoint (small areas)");
  render_cmd->footer(
      "Examples:\n  actseq map render pruned_argoverse_PIT_10314_vector_map.xml --out pit.png\n"
      "  actseq map render map.xml --out crop.png --bbox 2500,1150,2650,1300 --px-per-m 8 --lane-ids");
  render_cmd->callback([render] { run_render(*render); });
}

}  // namespace actseq::cli
