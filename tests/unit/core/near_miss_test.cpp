// Near-miss matching: edit distances and the two-edit suggestion rule.
#include "yawscan/core/near_miss.hpp"

#include <gtest/gtest.h>

namespace yawscan::core {
namespace {

TEST(NearMiss, EditDistanceCountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(edit_distance("priority", "priority"), 0u);
  EXPECT_EQ(edit_distance("priorty", "priority"), 1u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

TEST(NearMiss, SuggestsOnlyNamesWithinTwoEdits) {
  const std::vector<std::string> known{"height", "thickness", "material"};
  EXPECT_EQ(closest_name("hieght", known), "height");
  EXPECT_EQ(closest_name("materail", known), "material");
  EXPECT_EQ(closest_name("colour", known), "");
}

}  // namespace
}  // namespace yawscan::core
