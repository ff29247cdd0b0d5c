// Requests that cannot be turned against the daemon: per-field caps checked before any work, replies that fit the
// frame cap whatever was stored, files named in requests opened without blocking and checked, and back-pressure
// that never looks like a stalled client (the partial-frame timer stops while graspd itself stops reading; a client
// that leaves its replies unread past the grace period, or its DISCONNECT_WHEN_SLOW queue overflowed while it was
// away, reads its SLOW_CONSUMER Error before the close).
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "daemon/request_files.hpp"
#include "daemon/request_limits.hpp"
#include "server_fixture.hpp"

namespace graspd::daemon::testing {
namespace {

namespace v1 = graspd::v1;

// Every checked string must be UTF-8: a byte that is not would reach the session manifest's JSON (nlohmann throws on
// it) and the logs. Found by fuzz_control: a note with a stray 0xb2 ended graspd with an uncaught type_error.
TEST(RequestLimits, AStringThatIsNotUtf8IsRefusedNamingTheByte) {
  v1::ClientMessage m;
  m.mutable_session_note()->set_text("caf\xc3\xa9 ok");
  EXPECT_FALSE(request_problem(m));
  for (const std::string& bad : {std::string("e\\\xe8\xb2`"), std::string("ab\xb2"), std::string("\xc0\xaf"),
                                std::string("\xed\xa0\x80"), std::string("\xf4\x90\x80\x80"), std::string("x\xe2\x82")}) {
    m.mutable_session_note()->set_text(bad);
    auto p = request_problem(m);
    ASSERT_TRUE(p) << "accepted a string that is not UTF-8";
    EXPECT_NE(p->find("session_note.text: not UTF-8 at byte"), std::string::npos) << *p;
  }
  m.mutable_set_object()->set_name("mu\xffg");
  ASSERT_TRUE(request_problem(m));
  EXPECT_EQ(*request_problem(m), "set_object.name: not UTF-8 at byte 2 (0xff)");
}

TEST(RequestLimits, EachCapAndCharacterRuleNamesItsField) {
  v1::ClientMessage m;
  m.mutable_set_object()->set_name(std::string(1 << 20, 'x'));
  auto p = request_problem(m);
  ASSERT_TRUE(p);
  EXPECT_EQ(*p, "set_object.name: 1048576 bytes, over the 128-byte cap");
  m.mutable_set_object()->set_name("");
  ASSERT_TRUE(request_problem(m));
  EXPECT_EQ(*request_problem(m), "set_object.name: required (at most 128 bytes)");
  m.mutable_set_object()->set_name("cup");
  EXPECT_FALSE(request_problem(m));

  m.mutable_load_tree()->set_path(std::string("/path/tree2.gmt\0/../../etc/shadow", 33));
  ASSERT_TRUE(request_problem(m));
  EXPECT_NE(request_problem(m)->find("load_tree.path: a control character (0x00) at byte 15; NUL"), std::string::npos)
      << *request_problem(m);

  m.mutable_session_start()->set_object("mug");
  m.mutable_session_start()->set_session_id("bad\nname");
  ASSERT_TRUE(request_problem(m));
  EXPECT_NE(request_problem(m)->find("session_start.session_id: a control character (0x0a) at byte 3"),
            std::string::npos);
  m.mutable_session_start()->set_session_id("a/b");
  EXPECT_NE(request_problem(m)->find("plain name"), std::string::npos);
  m.mutable_session_start()->set_session_id("ok-name");
  m.mutable_session_start()->set_attempts(999);
  m.mutable_session_start()->add_angles_deg(0);
  m.mutable_session_start()->add_angles_deg(30);
  m.mutable_session_start()->add_angles_deg(60);
  m.mutable_session_start()->add_angles_deg(90);
  m.mutable_session_start()->add_angles_deg(120);
  m.mutable_session_start()->add_angles_deg(150);
  ASSERT_TRUE(request_problem(m));
  EXPECT_NE(request_problem(m)->find("5994 trials, over the cap of 5000"), std::string::npos) << *request_problem(m);
  m.mutable_session_start()->set_attempts(10);
  EXPECT_FALSE(request_problem(m));
  m.mutable_session_start()->set_object(std::string("mu\xc2\x85g"));  // U+0085, a C1 control (NEL)
  EXPECT_NE(request_problem(m)->find("session_start.object: a control character"), std::string::npos);

  m.mutable_session_note()->set_text("two\nlines\tand a tab");
  EXPECT_FALSE(request_problem(m));
  m.mutable_session_note()->set_text("escape \x1b[2J");
  EXPECT_TRUE(request_problem(m));
  m.mutable_session_note()->set_text(std::string(kMaxNoteBytes + 1, 'n'));
  EXPECT_EQ(*request_problem(m), "session_note.text: 4097 bytes, over the 4096-byte cap");
  m.mutable_authenticate()->set_token(std::string(2000, 't'));
  EXPECT_EQ(*request_problem(m), "authenticate.token: 2000 bytes, over the 1024-byte cap");
}

TEST(RequestLimits, AStatusReplyWithAHugeStoredStringIsCutToFitTheFrameCap) {
  v1::ServerMessage m;
  m.mutable_reply()->set_request_id(9);
  m.mutable_reply()->mutable_status()->set_object_name(std::string(2 << 20, 'o'));
  m.mutable_reply()->mutable_status()->mutable_session()->set_last_message("kept as it is");
  m.mutable_reply()->set_ok(true);
  ASSERT_TRUE(fit_to_frame_cap(m, 1 << 20));
  EXPECT_LT(m.ByteSizeLong(), 1u << 20);
  EXPECT_EQ(m.reply().request_id(), 9u);
  EXPECT_TRUE(m.reply().ok());
  EXPECT_NE(m.reply().status().object_name().find("...(cut from 2097152 bytes)"), std::string::npos);
  EXPECT_EQ(m.reply().status().session().last_message(), "kept as it is");
  // Many devices, each under the cut: the reply cannot be cut to fit, so it says so under its request_id.
  v1::ServerMessage big;
  big.mutable_reply()->set_request_id(10);
  for (int i = 0; i < 3000; ++i) big.mutable_reply()->mutable_status()->add_devices()->set_message(std::string(1000, 'd'));
  ASSERT_TRUE(fit_to_frame_cap(big, 1 << 20));
  EXPECT_EQ(big.reply().request_id(), 10u);
  EXPECT_EQ(big.reply().error().code(), v1::ERROR_INTERNAL);
  EXPECT_NE(big.reply().error().message().find("over the 1048576-byte frame cap"), std::string::npos);
}

class RequestFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    char d[] = "/tmp/graspd-request-files-XXXXXX";
    ASSERT_NE(mkdtemp(d), nullptr);
    dir_ = d;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(RequestFiles, FifosDevicesDirectoriesSymlinksAndMissingFilesGetOneAnswerAtOnce) {
  const std::string fifo = dir_ + "/fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string real = dir_ + "/S01.toml";
  std::ofstream(real) << "not a subject\n";
  const std::string link = dir_ + "/link.toml";
  std::filesystem::create_symlink(real, link);
  const auto t0 = std::chrono::steady_clock::now();
  std::string first;
  for (const std::string& path : {fifo, std::string("/dev/zero"), dir_, link, dir_ + "/missing.toml"}) {
    auto r = read_request_file("session_start.subject", path, RequestFileKind::subject);
    ASSERT_FALSE(r) << path;
    const std::string general = r.error().message.substr(r.error().message.find("': ") + 3);
    if (first.empty()) first = general;
    EXPECT_EQ(general, first) << path << ": the answer must not tell one reason from another";
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1)) << "an open blocked";
  auto ok = read_request_file("session_start.subject", real, RequestFileKind::subject);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(*ok, "not a subject\n");
}

TEST_F(RequestFiles, AFileOverItsKindsCapIsRefusedWithItsSize) {
  const std::string big = dir_ + "/big.toml";
  {
    std::ofstream out(big);
    out << std::string(kMaxSubjectFileBytes + 1, '#');
  }
  auto r = read_request_file("session_start.subject", big, RequestFileKind::subject);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("1048577 bytes, over the 1048576-byte cap for a subject file"), std::string::npos)
      << r.error().message;
  auto t = load_request_tree(big);
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().message.rfind("load_tree.path: ", 0), 0u) << t.error().message;
}

// Sends `count` GetStatus requests from a thread (the socket blocks once graspd stops reading).
std::thread send_status_requests(TestClient& c, std::uint64_t count, std::atomic<bool>& done) {
  return std::thread([&c, count, &done] {
    for (std::uint64_t i = 1; i <= count; ++i) {
      v1::ClientMessage r;
      r.set_request_id(i);
      r.mutable_get_status();
      if (!c.send(r)) break;
    }
    done = true;
  });
}

TEST_F(ServerFixture, GraspdsOwnPauseInReadingIsNotBlamedOnTheClientAsAStalledFrame) {
  config_.send_buffer_bytes = 8192;
  ServerOptions o;
  o.partial_frame_timeout_ns = 200 * core::kNsPerMs;
  start(o);
  auto c = unix_client(8192);
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  constexpr std::uint64_t kRequests = 5000;
  std::atomic<bool> done{false};
  auto sender = send_status_requests(c, kRequests, done);
  // Away for several partial-frame timeouts while graspd has stopped reading (its replies unread).
  EXPECT_FALSE(eventually([&] { return done.load(); }, std::chrono::milliseconds(1000)));
  std::uint64_t next = 1;
  while (next <= kRequests && c.read(m, std::chrono::seconds(10)) == ReadStatus::message) {
    ASSERT_FALSE(m.has_error()) << m.error().message();
    ASSERT_EQ(m.reply().request_id(), next);
    ++next;
  }
  sender.join();
  EXPECT_EQ(next, kRequests + 1);
}

TEST_F(ServerFixture, AClientThatLeavesItsRepliesUnreadPastTheGraceReadsSlowConsumerThenTheClose) {
  config_.send_buffer_bytes = 8192;
  config_.slow_client_grace_ms = 300;
  start();
  auto c = unix_client(8192);
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  std::atomic<bool> done{false};
  auto sender = send_status_requests(c, 5000, done);
  // Away past the grace (the sender blocks: graspd stopped reading).
  EXPECT_FALSE(eventually([&] { return done.load(); }, std::chrono::milliseconds(1200)));
  std::uint64_t replies = 0;
  ReadStatus st;
  while ((st = c.read(m, std::chrono::seconds(10))) == ReadStatus::message && m.has_reply()) ++replies;
  ASSERT_EQ(st, ReadStatus::message);
  ASSERT_TRUE(m.has_error()) << m.DebugString();
  EXPECT_EQ(m.error().code(), v1::ERROR_SLOW_CONSUMER);
  EXPECT_GT(replies, 0u);
  EXPECT_LT(replies, 5000u);
  EXPECT_EQ(c.read(m, std::chrono::seconds(10)), ReadStatus::eof);
  ::shutdown(c.fd(), SHUT_RDWR);
  sender.join();
}

TEST_F(ServerFixture, ADisconnectWhenSlowClientAwayPastTheLingerReadsItsSlowConsumerError) {
  config_.send_buffer_bytes = 8192;
  ServerOptions o;
  o.close_linger_ns = 100 * core::kNsPerMs;  // the grace (30 s by default) holds the Error for the absent client
  start(o);
  auto c = unix_client(8192);
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(c.send(subscribe({v1::STREAM_PREDICTIONS}, v1::DISCONNECT_WHEN_SLOW, 4)));
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(eventually([&] { return server_->subscriber_count() == 1; }));
  v1::Prediction p;
  p.mutable_tag()->set_clip(std::string(200, 'c'));
  for (int i = 0; i < 2000 && server_->subscriber_count() == 1; ++i) {
    p.set_sequence(static_cast<std::uint64_t>(i));
    server_->publish(p);
  }
  ASSERT_TRUE(eventually([&] { return server_->subscriber_count() == 0; })) << "the queue never overflowed";
  // Away for several linger periods after the overflow (the absence itself is what is tested: nothing to wait on).
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ReadStatus st;
  while ((st = c.read(m, std::chrono::seconds(10))) == ReadStatus::message && m.has_prediction()) {
  }
  ASSERT_EQ(st, ReadStatus::message);
  ASSERT_TRUE(m.has_error()) << m.DebugString();
  EXPECT_EQ(m.error().code(), v1::ERROR_SLOW_CONSUMER);
  EXPECT_EQ(c.read(m, std::chrono::seconds(10)), ReadStatus::eof);
}

TEST_F(ServerFixture, AHugeNameIsRefusedAndStatusIsAnsweredAfterIt) {
  start();
  auto c = connected_unix();
  v1::ClientMessage set;
  set.set_request_id(1);
  set.mutable_set_object()->set_name(std::string(1000 * 1000, 'n'));
  ASSERT_TRUE(c.send(set));
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.reply().error().code(), v1::ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(m.reply().error().message(), "set_object.name: 1000000 bytes, over the 128-byte cap");
  v1::ClientMessage status;
  status.set_request_id(2);
  status.mutable_get_status();
  ASSERT_TRUE(c.send(status));
  ASSERT_EQ(c.read(m, std::chrono::seconds(2)), ReadStatus::message);
  EXPECT_EQ(m.reply().request_id(), 2u);
  EXPECT_TRUE(m.reply().ok());
  EXPECT_TRUE(handler_.names.empty());
}

}  // namespace
}  // namespace graspd::daemon::testing
