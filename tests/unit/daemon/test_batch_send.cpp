// BatchSend over real Unix socket pairs: every socket gets exactly its bytes, many sends take few system calls,
// a batch larger than the ring goes in chunks, and a full socket or a gone peer gives send(2)'s answers.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <vector>

#include "daemon/batch_send.hpp"

namespace graspd::daemon {
namespace {

struct Pair {
  int writer = -1;
  int reader = -1;
  Pair() {
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) == 0) {
      writer = fds[0];
      reader = fds[1];
      ::fcntl(writer, F_SETFL, O_NONBLOCK);
      ::fcntl(reader, F_SETFL, O_NONBLOCK);
    }
  }
  ~Pair() {
    if (writer >= 0) ::close(writer);
    if (reader >= 0) ::close(reader);
  }
  Pair(const Pair&) = delete;
  Pair& operator=(const Pair&) = delete;
  std::string drain() const {
    std::string out;
    char buf[4096];
    for (;;) {
      const auto n = ::read(reader, buf, sizeof buf);
      if (n <= 0) return out;
      out.append(buf, static_cast<std::size_t>(n));
    }
  }
};

std::unique_ptr<BatchSend> open_or_skip(unsigned entries, std::string& why) {
  auto b = BatchSend::open(entries);
  if (!b) {
    why = b.error().message;
    return nullptr;
  }
  return std::move(*b);
}

#define OPEN_OR_SKIP(var, entries)                                                          \
  std::string why_##var;                                                                    \
  auto var = open_or_skip(entries, why_##var);                                              \
  if (!var) GTEST_SKIP() << "this kernel refuses io_uring (" << why_##var << "); graspd then " \
                            "writes with send(2), which the server tests with server.io_uring = false cover"

TEST(BatchSend, EverySocketGetsExactlyItsBytesInFewSystemCalls) {
  OPEN_OR_SKIP(batch, 256);
  constexpr int kSockets = 200;
  std::vector<std::unique_ptr<Pair>> pairs;
  std::vector<std::string> heads, tails;
  std::vector<std::array<asio::const_buffer, 2>> buffers(kSockets);
  for (int i = 0; i < kSockets; ++i) {
    pairs.push_back(std::make_unique<Pair>());
    ASSERT_GE(pairs.back()->writer, 0);
    heads.push_back("frame-" + std::to_string(i) + ":");
    tails.push_back(std::string(static_cast<std::size_t>(100 + i), static_cast<char>('a' + i % 26)));
  }
  for (int i = 0; i < kSockets; ++i) {
    buffers[i] = {asio::buffer(heads[i]), asio::buffer(tails[i])};
    batch->add(pairs[i]->writer, buffers[i]);
  }
  EXPECT_EQ(batch->size(), static_cast<std::size_t>(kSockets));
  const auto results = batch->flush();
  ASSERT_FALSE(batch->failure()) << batch->failure()->message;
  ASSERT_EQ(results.size(), static_cast<std::size_t>(kSockets));
  for (int i = 0; i < kSockets; ++i) {
    EXPECT_EQ(results[i], static_cast<long>(heads[i].size() + tails[i].size())) << "socket " << i;
    EXPECT_EQ(pairs[i]->drain(), heads[i] + tails[i]) << "socket " << i;
  }
  EXPECT_LE(batch->system_calls(), 3u) << "200 sends should go in one io_uring_enter (a retry or two at most)";
  EXPECT_EQ(batch->size(), 0u) << "flush() empties the batch";
}

TEST(BatchSend, ABatchLargerThanTheRingGoesInChunks) {
  OPEN_OR_SKIP(batch, 8);
  constexpr int kSockets = 50;
  std::vector<std::unique_ptr<Pair>> pairs;
  const std::string text = "the same event for everyone";
  const std::array<asio::const_buffer, 1> one{asio::buffer(text)};
  for (int i = 0; i < kSockets; ++i) {
    pairs.push_back(std::make_unique<Pair>());
    batch->add(pairs.back()->writer, one);
  }
  const auto results = batch->flush();
  ASSERT_EQ(results.size(), static_cast<std::size_t>(kSockets));
  for (int i = 0; i < kSockets; ++i) {
    EXPECT_EQ(results[i], static_cast<long>(text.size())) << "socket " << i;
    EXPECT_EQ(pairs[i]->drain(), text) << "socket " << i;
  }
  EXPECT_GE(batch->system_calls(), 7u) << "50 sends through an 8-entry ring take at least 7 calls";
}

TEST(BatchSend, AFullSocketAnswersEagainAndAGonePeerEpipeWithoutASignal) {
  OPEN_OR_SKIP(batch, 8);
  Pair full, gone, fine;
  const std::string chunk(4096, 'x');
  while (::send(full.writer, chunk.data(), chunk.size(), MSG_DONTWAIT) > 0) {
  }
  ASSERT_TRUE(errno == EAGAIN || errno == EWOULDBLOCK);
  ::close(gone.reader);
  gone.reader = -1;
  const std::string text = "event";
  const std::array<asio::const_buffer, 1> one{asio::buffer(text)};
  batch->add(full.writer, one);
  batch->add(gone.writer, one);
  batch->add(fine.writer, one);
  const auto results = batch->flush();  // SIGPIPE would end the test here
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(results[0], -EAGAIN) << "a full socket takes nothing and must not block the batch";
  EXPECT_EQ(results[1], -EPIPE);
  EXPECT_EQ(results[2], static_cast<long>(text.size())) << "the sends after a failed one still go out";
  EXPECT_EQ(fine.drain(), text);
  EXPECT_FALSE(batch->failure()) << "one socket's error is not the ring's";
}

TEST(BatchSend, ABrokenRingSaysWhyAndMarksEveryUnsentWriteAsFailed) {
  OPEN_OR_SKIP(batch, 8);
  Pair a, b;
  const std::string text = "event";
  const std::array<asio::const_buffer, 1> one{asio::buffer(text)};
  batch->add(a.writer, one);
  batch->add(b.writer, one);
  ASSERT_EQ(::close(batch->ring_fd()), 0);
  const auto results = batch->flush();
  ASSERT_TRUE(batch->failure()) << "io_uring_enter on a closed ring must fail";
  EXPECT_NE(batch->failure()->message.find("io_uring_enter"), std::string::npos) << batch->failure()->message;
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0], -EIO) << "an outcome the ring cannot tell is a failure: the caller closes that client";
  EXPECT_EQ(results[1], -EIO);
  EXPECT_EQ(a.drain(), "");
  EXPECT_TRUE(batch->flush().empty()) << "a broken ring's next flush has nothing queued";
}

TEST(BatchSend, AnEmptyFlushMakesNoCall) {
  OPEN_OR_SKIP(batch, 8);
  EXPECT_TRUE(batch->flush().empty());
  EXPECT_EQ(batch->system_calls(), 0u);
}

}  // namespace
}  // namespace graspd::daemon
