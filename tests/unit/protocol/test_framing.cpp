// Framing: round trips, byte-by-byte splits, the size cap, truncation and garbage, against protobuf's own
// delimited writer and reader.
#include <gtest/gtest.h>

#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>

#include "graspd/v1/graspd.pb.h"
#include "protocol/framing.hpp"

namespace graspd::protocol {
namespace {

namespace v1 = graspd::v1;

v1::ServerMessage sample_prediction(std::uint64_t sequence) {
  v1::ServerMessage m;
  auto* p = m.mutable_prediction();
  p->set_t_ns(1'000'000'000 + static_cast<std::int64_t>(sequence));
  p->set_sequence(sequence);
  p->mutable_tag()->set_clip("S01-a30-t04");
  p->mutable_tag()->set_frame(120 + static_cast<std::uint32_t>(sequence));
  p->set_zone(v1::ZONE_NEAR);
  p->set_cf(0.25);
  for (int i = 0; i < 22; ++i) p->mutable_blended()->add_angles_rad(0.01 * i);
  return m;
}

std::string delimited_by_protobuf(const std::vector<v1::ServerMessage>& messages) {
  std::string bytes;
  google::protobuf::io::StringOutputStream os(&bytes);
  for (const auto& m : messages) EXPECT_TRUE(google::protobuf::util::SerializeDelimitedToZeroCopyStream(m, &os));
  return bytes;
}

TEST(Framing, EncoderWritesExactlyWhatProtobufsDelimitedWriterWrites) {
  std::vector<v1::ServerMessage> messages{sample_prediction(1), sample_prediction(2), v1::ServerMessage{}};
  std::string ours;
  for (const auto& m : messages) ASSERT_TRUE(encode_frame(m, ours));
  EXPECT_EQ(ours, delimited_by_protobuf(messages));
}

TEST(Framing, ProtobufsDelimitedReaderReadsOurFrames) {
  std::string bytes;
  for (std::uint64_t i = 1; i <= 3; ++i) ASSERT_TRUE(encode_frame(sample_prediction(i), bytes));
  google::protobuf::io::ArrayInputStream is(bytes.data(), static_cast<int>(bytes.size()));
  for (std::uint64_t i = 1; i <= 3; ++i) {
    v1::ServerMessage m;
    bool eof = false;
    ASSERT_TRUE(google::protobuf::util::ParseDelimitedFromZeroCopyStream(&m, &is, &eof));
    EXPECT_EQ(m.prediction().sequence(), i);
  }
}

TEST(Framing, DecoderRoundTripsFramesFedWhole) {
  const std::string bytes = delimited_by_protobuf({sample_prediction(7), sample_prediction(8)});
  FrameDecoder d;
  d.feed(bytes.data(), bytes.size());
  v1::ServerMessage m;
  auto r = d.next(m);
  ASSERT_EQ(r.status, DecodeStatus::frame);
  EXPECT_EQ(r.offset, 0u);
  EXPECT_EQ(m.prediction().sequence(), 7u);
  EXPECT_EQ(m.prediction().tag().frame(), 127u);
  r = d.next(m);
  ASSERT_EQ(r.status, DecodeStatus::frame);
  EXPECT_EQ(m.prediction().sequence(), 8u);
  EXPECT_EQ(d.next(m).status, DecodeStatus::need_more);
  EXPECT_EQ(d.consumed(), bytes.size());
  EXPECT_FALSE(d.mid_frame());
}

TEST(Framing, EmptyEnvelopeIsAZeroLengthFrame) {
  std::string bytes;
  ASSERT_TRUE(encode_frame(v1::ClientMessage{}, bytes));
  ASSERT_EQ(bytes, std::string(1, '\0'));
  FrameDecoder d;
  d.feed(bytes.data(), bytes.size());
  v1::ClientMessage m;
  EXPECT_EQ(d.next(m).status, DecodeStatus::frame);
  EXPECT_EQ(m.body_case(), v1::ClientMessage::BODY_NOT_SET);
}

TEST(Framing, SplitAtEveryByteBoundaryGivesTheSameFrames) {
  const std::string bytes = delimited_by_protobuf({sample_prediction(1), sample_prediction(2), sample_prediction(3)});
  for (std::size_t cut = 0; cut <= bytes.size(); ++cut) {
    FrameDecoder d;
    std::vector<std::uint64_t> seen;
    v1::ServerMessage m;
    auto drain = [&] {
      for (;;) {
        auto r = d.next(m);
        if (r.status != DecodeStatus::frame) {
          ASSERT_EQ(r.status, DecodeStatus::need_more) << "cut " << cut;
          return;
        }
        seen.push_back(m.prediction().sequence());
      }
    };
    d.feed(bytes.data(), cut);
    drain();
    d.feed(bytes.data() + cut, bytes.size() - cut);
    drain();
    EXPECT_EQ(seen, (std::vector<std::uint64_t>{1, 2, 3})) << "cut " << cut;
  }
}

TEST(Framing, OneByteAtATimeGivesTheSameFrames) {
  const std::string bytes = delimited_by_protobuf({sample_prediction(4), sample_prediction(5)});
  FrameDecoder d;
  std::vector<std::uint64_t> seen;
  v1::ServerMessage m;
  for (char c : bytes) {
    d.feed(&c, 1);
    while (d.next(m).status == DecodeStatus::frame) seen.push_back(m.prediction().sequence());
  }
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{4, 5}));
}

TEST(Framing, OversizeLengthPrefixIsReportedBeforeAnyBodyByte) {
  std::string prefix;
  append_varint(kMaxFrameBytes + 1, prefix);
  FrameDecoder d;
  d.feed(prefix.data(), prefix.size());  // the prefix alone, no body
  v1::ClientMessage m;
  auto r = d.next(m);
  EXPECT_EQ(r.status, DecodeStatus::oversize);
  EXPECT_EQ(r.frame_bytes, kMaxFrameBytes + 1);
  EXPECT_NE(r.message().find("1048577"), std::string::npos) << r.message();
  EXPECT_EQ(d.next(m).status, DecodeStatus::oversize) << "the decoder stays failed";
}

TEST(Framing, FrameOfExactlyTheCapIsAccepted) {
  v1::ServerMessage m;
  m.mutable_error()->set_message(std::string(kMaxFrameBytes - 8, 'x'));
  // Pad or trim so the envelope is exactly the cap.
  const std::size_t over = m.ByteSizeLong() - kMaxFrameBytes + 0;
  m.mutable_error()->mutable_message()->resize(m.error().message().size() - over);
  ASSERT_EQ(m.ByteSizeLong(), kMaxFrameBytes);
  std::string bytes;
  ASSERT_TRUE(encode_frame(m, bytes));
  FrameDecoder d;
  d.feed(bytes.data(), bytes.size());
  v1::ServerMessage out;
  EXPECT_EQ(d.next(out).status, DecodeStatus::frame);
  m.mutable_error()->mutable_message()->push_back('y');
  std::string too_big;
  auto status = encode_frame(m, too_big);
  EXPECT_FALSE(status);
  EXPECT_TRUE(too_big.empty());
}

TEST(Framing, SmallerCapIsHonoured) {
  const std::string bytes = delimited_by_protobuf({sample_prediction(1)});
  FrameDecoder d(16);
  d.feed(bytes.data(), bytes.size());
  v1::ServerMessage m;
  EXPECT_EQ(d.next(m).status, DecodeStatus::oversize);
}

TEST(Framing, TruncatedFrameNeedsMoreAndIsMidFrame) {
  const std::string bytes = delimited_by_protobuf({sample_prediction(1)});
  FrameDecoder d;
  d.feed(bytes.data(), bytes.size() - 1);
  v1::ServerMessage m;
  EXPECT_EQ(d.next(m).status, DecodeStatus::need_more);
  EXPECT_TRUE(d.mid_frame());
  EXPECT_EQ(d.pending_frame_bytes(), bytes.size() - 2);  // one-byte prefix
}

TEST(Framing, RunawayVarintIsBad) {
  const std::string bytes(11, '\xff');
  FrameDecoder d;
  d.feed(bytes.data(), 9);
  v1::ClientMessage m;
  EXPECT_EQ(d.next(m).status, DecodeStatus::need_more) << "nine continuation bytes could still end";
  d.feed(bytes.data() + 9, 2);
  EXPECT_EQ(d.next(m).status, DecodeStatus::bad_varint);
}

TEST(Framing, TenthVarintByteOverSixtyFourBitsIsBad) {
  std::string bytes(9, '\x80');
  bytes.push_back('\x02');  // bit 64 set
  FrameDecoder d;
  d.feed(bytes.data(), bytes.size());
  v1::ClientMessage m;
  EXPECT_EQ(d.next(m).status, DecodeStatus::bad_varint);
}

TEST(Framing, GarbageBodyIsAParseErrorAtItsOffset) {
  std::string bytes = delimited_by_protobuf({sample_prediction(1)});
  const std::size_t second = bytes.size();
  bytes += "\x04\xff\xff\xff\xff";  // wire type 7 does not exist
  FrameDecoder d;
  d.feed(bytes.data(), bytes.size());
  v1::ServerMessage m;
  EXPECT_EQ(d.next(m).status, DecodeStatus::frame);
  auto r = d.next(m);
  EXPECT_EQ(r.status, DecodeStatus::parse_error);
  EXPECT_EQ(r.offset, second);
  EXPECT_EQ(r.frame_bytes, 4u);
}

TEST(Framing, AppendVarintMatchesKnownEncodings) {
  std::string out;
  append_varint(300, out);
  EXPECT_EQ(out, std::string("\xac\x02"));
  out.clear();
  append_varint(0, out);
  EXPECT_EQ(out, std::string(1, '\0'));
}

}  // namespace
}  // namespace graspd::protocol
