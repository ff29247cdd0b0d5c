// The graspd.v1 schema: enum names clients rely on, field numbers that must never change, unknown-field
// tolerance.
#include <gtest/gtest.h>

#include "graspd/v1/clip.pb.h"
#include "graspd/v1/graspd.pb.h"
#include "protocol/framing.hpp"

namespace graspd::protocol {
namespace {

namespace v1 = graspd::v1;
using google::protobuf::Descriptor;

int field_number(const Descriptor* d, const char* name) {
  const auto* f = d->FindFieldByName(name);
  return f ? f->number() : -1;
}

TEST(Schema, PackageIsGraspdV1) {
  EXPECT_EQ(v1::ClientMessage::descriptor()->full_name(), "graspd.v1.ClientMessage");
  EXPECT_EQ(v1::ServerMessage::descriptor()->full_name(), "graspd.v1.ServerMessage");
}

// Changing any of these numbers breaks every deployed client: move the old one to `reserved` instead.
TEST(Schema, EnvelopeFieldNumbersAreStable) {
  const auto* s = v1::ServerMessage::descriptor();
  EXPECT_EQ(field_number(s, "hello"), 1);
  EXPECT_EQ(field_number(s, "subscribe_reply"), 2);
  EXPECT_EQ(field_number(s, "prediction"), 3);
  EXPECT_EQ(field_number(s, "fused_frame"), 4);
  EXPECT_EQ(field_number(s, "device_status"), 5);
  EXPECT_EQ(field_number(s, "session_event"), 6);
  EXPECT_EQ(field_number(s, "reply"), 7);
  EXPECT_EQ(field_number(s, "error"), 8);
  const auto* c = v1::ClientMessage::descriptor();
  EXPECT_EQ(field_number(c, "request_id"), 1);
  EXPECT_EQ(field_number(c, "subscribe"), 10);
  EXPECT_EQ(field_number(c, "authenticate"), 11);
  EXPECT_EQ(field_number(c, "get_status"), 12);
  EXPECT_EQ(field_number(c, "session_status"), 21);
  EXPECT_EQ(field_number(c, "session_resume"), 22);
  EXPECT_EQ(field_number(c, "session_note"), 23);
  const auto* st = v1::SessionStart::descriptor();
  EXPECT_EQ(field_number(st, "attempts"), 4);
  EXPECT_EQ(field_number(st, "object_center"), 5);
  EXPECT_EQ(field_number(st, "auto_trigger"), 10);
  EXPECT_EQ(field_number(v1::SessionStatus::descriptor(), "session_dir"), 11);
  EXPECT_EQ(field_number(v1::SessionEvent::descriptor(), "trial_id"), 11);
  const auto* p = v1::Prediction::descriptor();
  EXPECT_EQ(field_number(p, "t_ns"), 1);
  EXPECT_EQ(field_number(p, "sequence"), 2);
  EXPECT_EQ(field_number(p, "latency_ns"), 10);
  EXPECT_EQ(field_number(p, "dropped_before"), 12);
  EXPECT_EQ(field_number(p, "arrival_ns"), 13);
}

TEST(Schema, EveryEnvelopeBodyIsInTheOneof) {
  for (const auto* d : {v1::ServerMessage::descriptor(), v1::ClientMessage::descriptor()}) {
    const auto* oneof = d->FindOneofByName("body");
    ASSERT_NE(oneof, nullptr);
    for (int i = 0; i < d->field_count(); ++i) {
      const auto* f = d->field(i);
      if (f->name() == "request_id") continue;
      EXPECT_EQ(f->containing_oneof(), oneof) << d->name() << "." << f->name();
    }
  }
}

TEST(Schema, DeliveryPolicyNamesAreTheDocumentedOnes) {
  EXPECT_EQ(v1::DeliveryPolicy_Name(v1::LATEST_ONLY), "LATEST_ONLY");
  EXPECT_EQ(v1::DeliveryPolicy_Name(v1::QUEUE_DROP_OLDEST), "QUEUE_DROP_OLDEST");
  EXPECT_EQ(v1::DeliveryPolicy_Name(v1::DISCONNECT_WHEN_SLOW), "DISCONNECT_WHEN_SLOW");
}

TEST(Schema, UnknownFieldsFromANewerPeerParseAndLeaveTheOneofEmpty) {
  std::string bytes;
  // field 999, varint, value 1: what a newer client's request would look like to this server.
  append_varint((999u << 3) | 0u, bytes);
  append_varint(1, bytes);
  v1::ClientMessage m;
  ASSERT_TRUE(m.ParseFromString(bytes));
  EXPECT_EQ(m.body_case(), v1::ClientMessage::BODY_NOT_SET);
}

TEST(Schema, FusedFrameCarriesTheFuseJsonFields) {
  const auto* d = v1::FusedFrame::descriptor();
  for (const char* name : {"t_ns", "shoulder", "elbow", "wrist", "fingertips", "palm", "hand_rad", "cf", "stale"}) {
    EXPECT_NE(d->FindFieldByName(name), nullptr) << name;
  }
}

// The object's grasp margin (protocol version 3): new numbers, none reused.
TEST(Schema, TheObjectsGraspMarginHasItsOwnFieldNumbers) {
  EXPECT_EQ(field_number(v1::SetObject::descriptor(), "margin_m"), 4);
  EXPECT_EQ(field_number(v1::SessionStart::descriptor(), "object_margin_m"), 13);
  EXPECT_EQ(field_number(v1::ServerStatus::descriptor(), "object_margin_m"), 10);
  EXPECT_EQ(field_number(v1::SessionStatus::descriptor(), "object_margin_m"), 16);
  EXPECT_EQ(field_number(v1::ClipHeader::descriptor(), "object_margin_m"), 17);
  EXPECT_GE(kProtocolVersion, 3u);
  // A SetObject from a client that predates the margin parses with margin 0: the plain box.
  v1::SetObject old;
  old.set_name("cup");
  old.mutable_size()->set_x(0.08);
  v1::SetObject read;
  ASSERT_TRUE(read.ParseFromString(old.SerializeAsString()));
  EXPECT_EQ(read.margin_m(), 0.0);
}

}  // namespace
}  // namespace graspd::protocol
