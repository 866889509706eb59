// The SUMO export in Argoverse 1 layout, without running SUMO: city codes of runs (argoverse_export.hpp).
#include <gtest/gtest.h>

#include "actseq/studies/argoverse_export.hpp"

namespace actseq::studies {
namespace {

TEST(ArgoverseExport, CityCodesAreLettersOnly) {
  EXPECT_EQ(argoverse_city_code("grid_town", 3), "GRIDTOWND");
  EXPECT_EQ(argoverse_city_code("grid_town", 0), "GRIDTOWNA");
  EXPECT_EQ(argoverse_city_code("x4", 26), "XBA");
  EXPECT_EQ(argoverse_city_code("42", 1), "SUMOB");
}

}  // namespace
}  // namespace actseq::studies
