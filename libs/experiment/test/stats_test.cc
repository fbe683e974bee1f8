// Describe on known sets: the sample SD, nearest-rank percentiles, empty and single sets.
#include "tentacle/experiment/stats.h"

#include <gtest/gtest.h>

namespace tentacle::experiment {
namespace {

TEST(Stats, DescribesASet) {
  std::vector<double> values;
  for (int i = 100; i >= 1; --i) values.push_back(i);  // 1..100, unsorted
  const Stats s = Describe(values);
  EXPECT_EQ(s.n, 100u);
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  EXPECT_NEAR(s.sd, 29.0115, 1e-4);  // sqrt(100 * 101 / 12)
  EXPECT_DOUBLE_EQ(s.p50, 50);
  EXPECT_DOUBLE_EQ(s.p99, 99);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 100);
}

TEST(Stats, SmallSets) {
  const Stats none = Describe({});
  EXPECT_EQ(none.n, 0u);
  EXPECT_EQ(none.mean, 0);
  const Stats one = Describe({7});
  EXPECT_EQ(one.sd, 0);
  EXPECT_EQ(one.p50, 7);
  EXPECT_EQ(one.p99, 7);
  const Stats three = Describe({3, 1, 2});
  EXPECT_DOUBLE_EQ(three.p50, 2);
  EXPECT_DOUBLE_EQ(three.p99, 3);
  EXPECT_DOUBLE_EQ(three.sd, 1);
  EXPECT_EQ(ToJson(three)["p99"], 3.0);
}

}  // namespace
}  // namespace tentacle::experiment
