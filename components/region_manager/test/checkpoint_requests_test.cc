#include "components/region_manager/core/checkpoint_requests.h"

#include <gtest/gtest.h>

namespace ralc::region_manager {
namespace {

using common::SecondsToNs;

TEST(CheckpointRequests, ASaveReportedInTimeIsNotAskedAgain) {
  CheckpointRequests r({20.0, 3});
  r.Asked(2, SecondsToNs(100));
  EXPECT_FALSE(r.Poll(SecondsToNs(110)));
  r.Saved(2);
  EXPECT_FALSE(r.unconfirmed());
  EXPECT_FALSE(r.Poll(SecondsToNs(500)));
}

TEST(CheckpointRequests, AnUnreportedSaveIsAskedAgainThenGivenUp) {
  CheckpointRequests r({20.0, 3});
  r.Asked(2, SecondsToNs(100));
  EXPECT_FALSE(r.Poll(SecondsToNs(119.9)));
  auto d = r.Poll(SecondsToNs(120));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->region_id, 2u);
  EXPECT_EQ(d->attempt, 2);
  EXPECT_FALSE(d->give_up);
  EXPECT_FALSE(r.Poll(SecondsToNs(130)));  // the retry period counts from the new ask
  d = r.Poll(SecondsToNs(140));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->attempt, 3);
  d = r.Poll(SecondsToNs(160));
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->give_up);
  EXPECT_EQ(r.given_up(), 1u);
  EXPECT_FALSE(r.unconfirmed());
  EXPECT_FALSE(r.Poll(SecondsToNs(1000)));
}

TEST(CheckpointRequests, AnOlderRegionsReportConfirmsNothingANewerOneDoes) {
  CheckpointRequests r({20.0, 3});
  r.Asked(3, SecondsToNs(0));
  r.Saved(2);  // a late report of the previous region's save
  EXPECT_EQ(r.unconfirmed(), 3u);
  r.Saved(4);  // a newer checkpoint holds region 3 too
  EXPECT_FALSE(r.unconfirmed());
}

TEST(CheckpointRequests, ANewerRegionReplacesAnUnconfirmedOneAndClearForgets) {
  CheckpointRequests r({20.0, 2});
  r.Asked(1, SecondsToNs(0));
  r.Asked(2, SecondsToNs(10));
  const auto d = r.Poll(SecondsToNs(30));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->region_id, 2u);
  r.Clear();
  EXPECT_FALSE(r.Poll(SecondsToNs(100)));
}

TEST(CheckpointRequests, BadOptionsAreRefused) {
  EXPECT_THROW(CheckpointRequests({0.0, 3}), std::invalid_argument);
  EXPECT_THROW(CheckpointRequests({20.0, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace ralc::region_manager
