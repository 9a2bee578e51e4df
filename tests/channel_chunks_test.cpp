#include "host/stack/channel_chunks.hpp"

#include <gtest/gtest.h>

namespace matchboost {
namespace {

TEST(ChannelChunks, EverythingInOneChunkWhenItFits) {
  const ChannelChunks c = plan_channel_chunks(17, 1000, 500, 1 << 20, 65535, "test");
  EXPECT_EQ(c.count(), 1);
  EXPECT_EQ(c.size(0), 17);
}

TEST(ChannelChunks, SplitsByTheWiderBindingAndCoversEveryChannelOnce) {
  // 100 channels of 3000-byte outputs under a 10000-byte binding: 3 per chunk.
  const ChannelChunks c = plan_channel_chunks(100, 1000, 3000, 10000, 65535, "test");
  EXPECT_EQ(c.channels_per_chunk, 3);
  EXPECT_EQ(c.count(), 34);
  int covered = 0;
  for (int k = 0; k < c.count(); ++k) {
    EXPECT_EQ(c.first(k), covered);
    EXPECT_LE(static_cast<std::size_t>(c.size(k)) * 3000, 10000u);
    covered += c.size(k);
  }
  EXPECT_EQ(covered, 100);
  EXPECT_EQ(c.size(c.count() - 1), 1);
}

TEST(ChannelChunks, RespectsTheWorkgroupCountLimit) {
  const ChannelChunks c = plan_channel_chunks(70000, 4, 4, 1ull << 30, 65535, "test");
  EXPECT_EQ(c.channels_per_chunk, 65535);
  EXPECT_EQ(c.count(), 2);
}

TEST(ChannelChunks, OneChannelTooLargeForABindingIsAnError) {
  EXPECT_THROW(plan_channel_chunks(1, 2048, 16, 1024, 65535, "test"), std::runtime_error);
}

}  // namespace
}  // namespace matchboost
