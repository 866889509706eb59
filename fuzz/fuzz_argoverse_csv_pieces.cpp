// libFuzzer target, differential: the CSV reader's parallel path (pieces parsed on two threads, merged in file
// order) may only ever return the scene the serial reader returns for the same bytes; it gives up on anything else.
#include <tbb/task_arena.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>

#include "actseq/core/error.hpp"
#include "actseq/data/argoverse_csv.hpp"

namespace {

bool same_scene(const actseq::data::Scene& a, const actseq::data::Scene& b) {
  if (a.city != b.city || a.tracks.size() != b.tracks.size()) return false;
  for (std::size_t t = 0; t < a.tracks.size(); ++t) {
    const auto& x = a.tracks[t];
    const auto& y = b.tracks[t];
    if (x.id != y.id || x.type != y.type || x.samples.size() != y.samples.size()) return false;
    for (std::size_t k = 0; k < x.samples.size(); ++k)
      if (x.samples[k].t_s != y.samples[k].t_s || x.samples[k].x_m != y.samples[k].x_m ||
          x.samples[k].y_m != y.samples[k].y_m)
        return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  // Pieces of 64 B to 4 KiB: a few rows each (an Argoverse row is about 90 B), so a short input has many boundaries
  // and the parallel path does not give up on every line being longer than a piece.
  const std::size_t piece_bytes = 64 + 16 * std::size_t{data[0]};
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("fuzz_csv_pieces." + std::to_string(getpid()) + ".csv");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  }
  static tbb::task_arena arena(2);
  const std::optional<actseq::data::Scene> pieces =
      arena.execute([&] { return actseq::data::detail::read_argoverse_csv_in_pieces(path, piece_bytes); });
  if (!pieces) return 0;
  try {
    const actseq::data::Scene serial = actseq::data::parse_argoverse_csv(text, path.string());
    if (!same_scene(*pieces, serial)) std::abort();  // the parallel path read the file differently
  } catch (const actseq::Error&) {
    std::abort();  // the parallel path took a file the serial reader refuses
  }
  return 0;
}
