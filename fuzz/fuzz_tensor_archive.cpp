// libFuzzer target: the record check that runs before LibTorch reads weights.pt or checkpoint.pt must accept any
// bytes, throwing only InputError, and never read outside them (ASan). LibTorch itself is not in the fuzz build:
// what this check passes is what LibTorch is trusted with (tests/predictor/test_damaged_tensors.cpp).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "actseq/core/error.hpp"
#include "actseq/predictor/tensor_archive.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    actseq::predictor::check_tensor_archive(bytes, "fuzz/weights.pt");
  } catch (const actseq::InputError&) {
    // A damaged archive refused with a message: the expected outcome for garbage.
  } catch (...) {
    std::abort();  // any other exception is a bug of the check
  }
  return 0;
}
