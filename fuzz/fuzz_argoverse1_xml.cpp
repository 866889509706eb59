// libFuzzer target: the Argoverse 1 vector-map reader must accept any bytes, throwing only actseq::Error.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "actseq/core/error.hpp"
#include "actseq/map/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)actseq::map::parse_argoverse1_xml(text, "fuzz.xml");
  } catch (const actseq::InternalError&) {
    std::abort();  // a broken invariant is a bug, not a rejected input
  } catch (const actseq::Error&) {
    // Rejected input with a message: the expected outcome for garbage.
  }
  return 0;
}
