#include "model/common/batch_shard.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "model/common/dropout.h"

namespace troupe::model {
namespace {

TEST(BatchShard, RanksTakeConsecutiveEqualShares) {
  const auto second = BatchShard::of_rank(8, 1, 4);
  EXPECT_EQ(second.begin, 2);
  EXPECT_EQ(second.count, 2);
  EXPECT_EQ(second.global, 8);
  EXPECT_EQ(second.rows(std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}), (std::vector<int>{2, 3}));
  EXPECT_THROW(BatchShard::of_rank(6, 0, 4), Error);  // 6 samples do not split over 4
  EXPECT_THROW(BatchShard::of_rank(8, 4, 4), Error);
}

// A shard's draws are its rows of the whole batch's draws from the same generator state.
TEST(BatchShard, DrawsAreTheShardsRowsOfTheGlobalDraws) {
  torch::manual_seed(3);
  const auto whole = torch::randn({6, 2, 5});
  torch::manual_seed(3);
  const auto shard = BatchShard::of_rank(6, 2, 3);
  EXPECT_TRUE(torch::equal(shard.randn({2, 5}, torch::kFloat), whole.narrow(0, 4, 2)));
}

// Dropout in a declared shard drops exactly what it drops in those rows of the whole batch,
// for a leading dimension that folds samples with dancers too.
TEST(BatchShard, DropoutMasksAreTheWholeBatchsRows) {
  Dropout dropout(0.4);
  dropout->train();
  const auto x = torch::ones({4 * 3, 7, 5});  // 4 samples x 3 dancers, sample-major
  torch::manual_seed(11);
  const auto whole = dropout(x);
  torch::manual_seed(11);
  const auto shard = BatchShard::of_rank(4, 1, 2);
  const ShardScope scope(shard);
  EXPECT_EQ(current_shard(2).begin, 2);
  EXPECT_TRUE(torch::equal(dropout(x.narrow(0, 6, 6)), whole.narrow(0, 6, 6)));
}

TEST(BatchShard, WithoutAScopeTheBatchIsWhole) {
  EXPECT_EQ(current_shard(5).count, 5);
  EXPECT_EQ(shard_first_element(torch::ones({5, 3})), 0);
  {
    const ShardScope scope(BatchShard::of_rank(4, 1, 2));
    EXPECT_EQ(shard_first_element(torch::ones({2, 3})), 6);
  }
  EXPECT_EQ(current_shard(5).begin, 0);  // the scope ended
}

}  // namespace
}  // namespace troupe::model
