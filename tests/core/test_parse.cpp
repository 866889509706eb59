#include <gtest/gtest.h>

#include "actseq/core/error.hpp"
#include "actseq/core/parse.hpp"

namespace actseq {

TEST(ParseFiniteDouble, AcceptsWholeNumbersOnly) {
  EXPECT_EQ(parse_finite_double(" 12.5 "), 12.5);
  EXPECT_EQ(parse_finite_double("-3e2"), -300.0);
  EXPECT_EQ(parse_finite_double("+1"), 1.0);
  EXPECT_FALSE(parse_finite_double("12.5x"));
  EXPECT_FALSE(parse_finite_double(""));
  EXPECT_FALSE(parse_finite_double("nan"));
  EXPECT_FALSE(parse_finite_double("inf"));
  EXPECT_FALSE(parse_finite_double("1e400"));
}

TEST(ParseInt, RejectsFractionsAndGarbage) {
  EXPECT_EQ(parse_int("42"), 42);
  EXPECT_EQ(parse_int("-7"), -7);
  EXPECT_FALSE(parse_int("4.2"));
  EXPECT_FALSE(parse_int("None"));
}

TEST(Errors, NameFileAndLine) {
  const InputError e("map.xml", 12, "unknown node 7");
  EXPECT_STREQ(e.what(), "map.xml:12: unknown node 7");
  EXPECT_EQ(join_problems({"a", "b", "c"}, 2), "3 problems: a; b; ... and 1 more");
}

}  // namespace actseq
