// LibTorch's exceptions seen by the binaries' mains: a c10::Error becomes its first line, without the backtrace;
// any other exception is not LibTorch's.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <stdexcept>

#include "actseq/predictor/torch_errors.hpp"

namespace actseq::predictor {
namespace {

TEST(TorchErrors, ACTenErrorIsOneLineWithoutItsBacktrace) {
  std::exception_ptr error;
  try {
    (void)torch::matmul(torch::ones({2, 3}), torch::ones({2, 3}));  // shapes LibTorch refuses with a c10::Error
  } catch (...) {
    error = std::current_exception();
  }
  ASSERT_TRUE(error);
  const std::optional<std::string> message = torch_error_message(error);
  ASSERT_TRUE(message);
  EXPECT_NE(message->find("cannot be multiplied (2x3 and 2x3)"), std::string::npos) << *message;
  EXPECT_EQ(message->rfind("LibTorch: ", 0), 0U) << *message;
  EXPECT_EQ(message->find('\n'), std::string::npos) << *message;
  EXPECT_EQ(message->find("Exception raised from"), std::string::npos) << *message;
}

TEST(TorchErrors, OtherExceptionsAreNotLibTorchs) {
  // Some LibTorch operations throw a plain std::runtime_error (a view of the wrong size): that stays an internal error.
  EXPECT_FALSE(torch_error_message(std::make_exception_ptr(std::runtime_error("not torch"))));
  EXPECT_FALSE(torch_error_message(std::make_exception_ptr(42)));
}

}  // namespace
}  // namespace actseq::predictor
