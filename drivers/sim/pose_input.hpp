// Pose requests as text lines on a file descriptor (`graspctl emulate subject --poses` reads stdin): one word a
// line, `null`, `flat`, `fist` or `reach`; blank lines and `#` comments skipped. A reader thread polls the fd (so
// it stops promptly when asked) and hands each parsed pose, or an error naming the line, to callbacks.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <thread>

#include "core/result.hpp"
#include "drivers/sim/poses.hpp"

namespace graspd::drivers::sim {

// Splits bytes into lines and parses each: feed() as bytes arrive, then finish() at end of input.
class PoseLineParser {
 public:
  using OnPose = std::function<void(HeldPose)>;
  using OnError = std::function<void(const std::string&)>;
  PoseLineParser(OnPose on_pose, OnError on_error) : on_pose_(std::move(on_pose)), on_error_(std::move(on_error)) {}
  void feed(std::string_view bytes);
  void finish();  // a last line without a newline
  std::size_t lines() const { return line_no_; }

 private:
  void line(std::string_view text);
  OnPose on_pose_;
  OnError on_error_;
  std::string partial_;
  std::size_t line_no_ = 0;
};

// Reads `fd` on its own thread until end of input, an error, or stop(). The fd stays open (the caller's).
class PoseInputThread {
 public:
  PoseInputThread(int fd, PoseLineParser::OnPose on_pose, PoseLineParser::OnError on_error);
  ~PoseInputThread();  // stop() and join
  PoseInputThread(const PoseInputThread&) = delete;
  PoseInputThread& operator=(const PoseInputThread&) = delete;
  void stop();
  bool finished() const { return finished_.load(); }  // end of input seen

 private:
  void run(int fd);
  PoseLineParser parser_;
  std::atomic<bool> stop_{false}, finished_{false};
  std::thread thread_;
};

}  // namespace graspd::drivers::sim
