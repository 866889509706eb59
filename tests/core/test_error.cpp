// The error kinds and what the CLI makes of them: exit code and the word after "actseq:" (README "Command line").
#include <gtest/gtest.h>

#include <string>

#include "actseq/core/error.hpp"

namespace actseq {
namespace {

// What the CLI's runner prints and returns for an error that reaches it (apps/main.cpp).
struct Reported {
  std::string line;
  int exit_code;
};
Reported reported(const Error& e) { return {std::string("actseq: ") + e.kind() + ": " + e.what(), e.exit_code()}; }

TEST(InternalError, IsABugWithExitTenNotAFailedCheck) {
  try {
    throw InternalError("window of car in scene: no sample at or before t0 = 1.000 s");
  } catch (const Error& e) {  // caught as any actseq error, as the runner does
    const Reported r = reported(e);
    EXPECT_EQ(r.exit_code, 10);
    EXPECT_EQ(r.line, "actseq: internal error: window of car in scene: no sample at or before t0 = 1.000 s");
  }
}

TEST(Error, AFailedCheckAndTheInputKindsKeepTheirCodesAndSayError) {
  EXPECT_EQ(reported(Error("a.bin differs from b.bin: 1 difference")).line,
            "actseq: error: a.bin differs from b.bin: 1 difference");
  EXPECT_EQ(reported(Error("x")).exit_code, 1);
  EXPECT_EQ(reported(ConfigError("x")).exit_code, 2);
  EXPECT_EQ(reported(InputError("tracks.csv", 3, "bad row")).line, "actseq: error: tracks.csv:3: bad row");
  EXPECT_EQ(reported(InputError("x")).exit_code, 3);
  EXPECT_EQ(reported(MissingIdError("x")).exit_code, 4);
  EXPECT_EQ(reported(GeometryError("x")).exit_code, 5);
  EXPECT_EQ(reported(IoError("x")).exit_code, 6);
  EXPECT_EQ(reported(ExternalError("x")).exit_code, 7);
  EXPECT_EQ(reported(ExternalError("SUMO stopped")).line, "actseq: error: SUMO stopped");
}

}  // namespace
}  // namespace actseq
