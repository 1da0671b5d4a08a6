// End-to-end protection: CRC-8/SAE-J1850 and the rolling-counter checker.

#include <gtest/gtest.h>

#include <cstdint>
#include <string_view>

#include "hitch/vio/e2e.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/proprietary.hpp"

namespace hitch::vio {
namespace {

// The catalogue check value of CRC-8/SAE-J1850 (reveng: poly 0x1D, init 0xFF, xorout 0xFF).
constexpr std::uint8_t crc_of(std::string_view s) {
  std::uint8_t crc = kCrc8Init;
  for (char c : s) {
    const auto byte = static_cast<std::uint8_t>(c);
    crc = crc8_sae_j1850_update(crc, &byte, 1);
  }
  return crc8_sae_j1850_finish(crc);
}
static_assert(crc_of("123456789") == 0x4B);

TEST(CodecCrc8, CheckValue) {
  EXPECT_EQ(crc_of("123456789"), 0x4B);
  EXPECT_EQ(crc_of(""), 0x00);  // 0xFF ^ 0xFF
}

CanFrame command(std::uint8_t counter, std::uint8_t source = 0x80) {
  return encode(TrailerSteeringCommand{0.05, TrailerSteerMode::kSteer, counter}, source).frame;
}

TEST(CodecE2e, SequenceWithWraparoundIsOk) {
  E2eChecker checker;
  RollingCounter counter;
  EXPECT_EQ(checker.check(command(counter.next())).status, E2eStatus::kFirst);
  for (int i = 0; i < 40; ++i) {  // wraps 15 -> 0 twice
    const E2eResult r = checker.check(command(counter.next()));
    EXPECT_EQ(r.status, E2eStatus::kOk) << i;
    EXPECT_TRUE(r.accept());
  }
  EXPECT_EQ(checker.counts().ok, 41u);
  EXPECT_EQ(checker.counts().skipped + checker.counts().repeated, 0u);
}

TEST(CodecE2e, RollingCounterWraps) {
  RollingCounter c;
  for (int i = 0; i < 33; ++i) EXPECT_EQ(c.next(), i % 16);
}

TEST(CodecE2e, RepeatIsReportedAndKeepsTheReference) {
  E2eChecker checker;
  checker.check(command(7));
  const E2eResult r = checker.check(command(7));
  EXPECT_EQ(r.status, E2eStatus::kRepeated);
  EXPECT_FALSE(r.accept());
  EXPECT_EQ(checker.check(command(8)).status, E2eStatus::kOk);
  EXPECT_EQ(checker.counts().repeated, 1u);
}

TEST(CodecE2e, SkipReportsTheLostFramesAndResynchronises) {
  E2eChecker checker;
  checker.check(command(14));
  const E2eResult r = checker.check(command(2));  // 15, 0, 1 missing (across the wrap)
  EXPECT_EQ(r.status, E2eStatus::kSkipped);
  EXPECT_EQ(r.lost, 3);
  EXPECT_TRUE(r.accept());
  EXPECT_EQ(checker.check(command(3)).status, E2eStatus::kOk);
  // The largest gap that still counts as new: 8 ahead (7 lost).
  const E2eResult far = checker.check(command(11));
  EXPECT_EQ(far.status, E2eStatus::kSkipped);
  EXPECT_EQ(far.lost, 7);
  EXPECT_EQ(checker.counts().skipped, 2u);
  EXPECT_EQ(checker.counts().lost, 10u);
}

TEST(CodecE2e, StaleFrameIsRejectedAndKeepsTheReference) {
  E2eChecker checker;
  checker.check(command(5));
  checker.check(command(6));
  // A reordered frame arriving late: 6 -> 4 is "behind", not 14 frames lost.
  const E2eResult stale = checker.check(command(4));
  EXPECT_EQ(stale.status, E2eStatus::kStale);
  EXPECT_FALSE(stale.accept());
  EXPECT_EQ(checker.check(command(7)).status, E2eStatus::kOk);
  EXPECT_EQ(checker.counts().stale, 1u);
  EXPECT_EQ(checker.counts().lost, 0u);
}

TEST(CodecE2e, ThirdStaleFrameInARowResynchronises) {
  E2eChecker checker;
  checker.check(command(9));
  // The sender restarted with a counter behind the last one: two frames are rejected as stale,
  // the third is taken as the new reference, and the stream continues.
  EXPECT_EQ(checker.check(command(5)).status, E2eStatus::kStale);
  EXPECT_EQ(checker.check(command(6)).status, E2eStatus::kStale);
  EXPECT_EQ(checker.check(command(7)).status, E2eStatus::kSkipped);
  EXPECT_EQ(checker.check(command(8)).status, E2eStatus::kOk);
  EXPECT_EQ(checker.counts().stale, 2u);
}

TEST(CodecE2e, CorruptedByteIsAChecksumErrorNotACounterError) {
  E2eChecker checker;
  checker.check(command(0));
  CanFrame f = command(1);
  f.data[1] ^= 0x10;
  const E2eResult r = checker.check(f);
  EXPECT_EQ(r.status, E2eStatus::kChecksumMismatch);
  EXPECT_FALSE(r.accept());
  // The corrupted frame did not move the reference: the intact counter 1 is still "next".
  EXPECT_EQ(checker.check(command(1)).status, E2eStatus::kOk);
  EXPECT_EQ(checker.counts().checksum_mismatch, 1u);

  CanFrame crc_flip = command(2);
  crc_flip.data[7] ^= 0x01;
  EXPECT_EQ(checker.check(crc_flip).status, E2eStatus::kChecksumMismatch);
}

TEST(CodecE2e, StreamsArePerMessageAndSender) {
  E2eChecker checker;
  EXPECT_EQ(checker.check(command(4, 0x80)).status, E2eStatus::kFirst);
  EXPECT_EQ(checker.check(command(9, 0x90)).status, E2eStatus::kFirst);  // another sender
  const CanFrame fb =
      encode(TrailerSteeringFeedback{0.0, TrailerSteerMode::kSteer, false, false, false, 0, 4},
             0x81)
          .frame;
  EXPECT_EQ(checker.check(fb).status, E2eStatus::kFirst);  // another message
  EXPECT_EQ(checker.check(command(5, 0x80)).status, E2eStatus::kOk);
  EXPECT_EQ(checker.check(command(10, 0x90)).status, E2eStatus::kOk);
  checker.reset();
  EXPECT_EQ(checker.check(command(0, 0x80)).status, E2eStatus::kFirst);
}

TEST(CodecE2e, UnprotectedFramesAndAFullTable) {
  E2eChecker checker;
  const CanFrame guidance = encode(GuidanceSystemCommand{}, 0x80, 0x13).frame;
  EXPECT_EQ(checker.check(guidance).status, E2eStatus::kNotProtected);
  CanFrame short_frame = command(0);
  short_frame.dlc = 6;
  EXPECT_EQ(checker.check(short_frame).status, E2eStatus::kNotProtected);

  for (std::size_t i = 0; i < E2eChecker::kMaxStreams; ++i) {
    EXPECT_EQ(checker.check(command(0, static_cast<std::uint8_t>(i))).status, E2eStatus::kFirst);
  }
  EXPECT_EQ(checker.check(command(0, 0xF0)).status, E2eStatus::kTableFull);
  EXPECT_EQ(checker.counts().table_full, 1u);
}

}  // namespace
}  // namespace hitch::vio
