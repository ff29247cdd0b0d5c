// The match query's JSON line (matcher/tag_io.hpp): the object's optional grasp margin, its errors, and the round
// trip through format_query_line.
#include <gtest/gtest.h>

#include <string>

#include "matcher/tag_io.hpp"

namespace graspd::matcher {
namespace {

const std::string kArm = R"("arm":{"velocity":[1,0,0],"pole":[0,1,0],"forearm":[0,0,-1]},"effector":[0.5,0,0.9])";

std::string query(const std::string& object) { return "{" + kArm + R"(,"object":)" + object + "}"; }

TEST(QueryLine, WithoutAMarginTheObjectsMarginIsZero) {
  auto q = parse_query_line(query(R"({"center":[0.4,0,0.9],"size":[0.1,0.1,0.2]})"));
  ASSERT_TRUE(q) << q.error().message;
  EXPECT_EQ(q->object.margin_m, 0.0);
  EXPECT_EQ(format_query_line(*q).find("margin"), std::string::npos);
}

TEST(QueryLine, TheMarginIsReadAndWrittenBack) {
  auto q = parse_query_line(query(R"({"center":[0.4,0,0.9],"size":[0.1,0.1,0.2],"margin":0.1})"));
  ASSERT_TRUE(q) << q.error().message;
  EXPECT_EQ(q->object.margin_m, 0.1);
  auto again = parse_query_line(format_query_line(*q));
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->object.margin_m, 0.1);
  EXPECT_EQ(again->object.size_m.z, 0.2);
}

TEST(QueryLine, TheMarginMovesTheZone) {
  // The effector is 0.1 m from the box's centre on x: outside the 0.1 m box and its ×1.5 (0.075), inside the box
  // grown by 0.06 on every side (half edge 0.11).
  auto plain = parse_query_line(query(R"({"center":[0.4,0,0.9],"size":[0.1,0.1,0.2]})"));
  auto grown = parse_query_line(query(R"({"center":[0.4,0,0.9],"size":[0.1,0.1,0.2],"margin":0.06})"));
  ASSERT_TRUE(plain && grown);
  EXPECT_EQ(classify_zone(plain->effector_m, plain->object), Zone::far);
  EXPECT_EQ(classify_zone(grown->effector_m, grown->object), Zone::inside);
}

TEST(QueryLine, ABadMarginIsAnErrorNamingTheField) {
  auto negative = parse_query_line(query(R"({"center":[0,0,0],"size":[1,1,1],"margin":-0.01})"));
  ASSERT_FALSE(negative);
  EXPECT_EQ(negative.error().message, "field \"object.margin\": must be >= 0 m");
  auto text = parse_query_line(query(R"({"center":[0,0,0],"size":[1,1,1],"margin":"0.1"})"));
  ASSERT_FALSE(text);
  EXPECT_EQ(text.error().message, "field \"object.margin\": expected a number (metres)");
  auto huge = parse_query_line(query(R"({"center":[0,0,0],"size":[1,1,1],"margin":1e999})"));
  ASSERT_FALSE(huge);
}

}  // namespace
}  // namespace graspd::matcher
