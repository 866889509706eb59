// LibTorch's own exceptions (c10::Error, whose what() carries a C++ backtrace over many lines) seen from code that
// does not include LibTorch: the heavy binaries' mains report them as one line with the external-engine exit code (7)
// instead of a multi-line "internal error" (10). No LibTorch in this header; part of actseq::predictor_torch.
#pragma once

#include <exception>
#include <optional>
#include <string>

namespace actseq::predictor {

// "LibTorch: " and the first line of LibTorch's message, without its backtrace, when `error` is a c10::Error; nullopt
// for any other exception.
std::optional<std::string> torch_error_message(const std::exception_ptr& error);

}  // namespace actseq::predictor
