#include "actseq/predictor/torch_errors.hpp"

#include <torch/torch.h>

namespace actseq::predictor {

std::optional<std::string> torch_error_message(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const c10::Error& e) {
    const std::string what = e.what_without_backtrace();
    return "LibTorch: " + what.substr(0, what.find('\n'));
  } catch (...) {
    return std::nullopt;
  }
}

}  // namespace actseq::predictor
