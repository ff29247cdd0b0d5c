// SerialConfig text form: parse/to_string round trips and errors that name the bad token.
#include "drivers/transport/serial_config.hpp"

#include <gtest/gtest.h>

namespace graspd::drivers::transport {
namespace {

TEST(SerialConfig, ParsesTheUsualForms) {
  auto c = SerialConfig::parse("115200 8N1");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->baud, 115200);
  EXPECT_EQ(c->data_bits, 8);
  EXPECT_EQ(c->parity, Parity::none);
  EXPECT_EQ(c->stop_bits, 1);
  EXPECT_EQ(c->flow, FlowControl::none);
  auto d = SerialConfig::parse("  9600   7e2 rtscts ");
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(d->baud, 9600);
  EXPECT_EQ(d->data_bits, 7);
  EXPECT_EQ(d->parity, Parity::even);
  EXPECT_EQ(d->stop_bits, 2);
  EXPECT_EQ(d->flow, FlowControl::rtscts);
}

TEST(SerialConfig, ToStringRoundTrips) {
  for (const char* text : {"115200 8N1", "9600 7E2 rtscts", "38400 5O1", "4000000 6N2"}) {
    auto c = SerialConfig::parse(text);
    ASSERT_TRUE(c) << text;
    EXPECT_EQ(c->to_string(), text);
    EXPECT_EQ(SerialConfig::parse(c->to_string()).value(), c.value());
  }
}

TEST(SerialConfig, RejectsWithTheOffendingToken) {
  struct Case {
    const char* text;
    const char* fragment;
  };
  for (const Case& k : {Case{"115201 8N1", "baud 115201 is not a standard rate"}, Case{"fast 8N1", "'fast'"},
                        Case{"9600 9N1", "data bits '9'"}, Case{"9600 8X1", "parity 'X'"},
                        Case{"9600 8N3", "stop bits '3'"}, Case{"9600 8N1 xonxoff", "'xonxoff'"},
                        Case{"9600", "want 'BAUD 8N1"}, Case{"9600 8N", "framing '8N'"}}) {
    auto c = SerialConfig::parse(k.text);
    ASSERT_FALSE(c) << k.text;
    EXPECT_NE(c.error().message.find(k.fragment), std::string::npos) << c.error().message;
  }
}

TEST(SerialConfig, KnowsTheStandardRates) {
  EXPECT_TRUE(is_standard_baud(115200));
  EXPECT_TRUE(is_standard_baud(50));
  EXPECT_TRUE(is_standard_baud(4000000));
  EXPECT_FALSE(is_standard_baud(0));
  EXPECT_FALSE(is_standard_baud(-9600));
  EXPECT_FALSE(is_standard_baud(250000));
}

}  // namespace
}  // namespace graspd::drivers::transport
