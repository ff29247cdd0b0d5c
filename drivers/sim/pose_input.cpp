// Pose requests as text lines (see pose_input.hpp).
#include "drivers/sim/pose_input.hpp"

#include <poll.h>
#include <unistd.h>

#include <array>
#include <cerrno>

namespace graspd::drivers::sim {

void PoseLineParser::feed(std::string_view bytes) {
  for (char c : bytes) {
    if (c != '\n') {
      partial_.push_back(c);
      continue;
    }
    line(partial_);
    partial_.clear();
  }
}

void PoseLineParser::finish() {
  if (!partial_.empty()) line(partial_);
  partial_.clear();
}

void PoseLineParser::line(std::string_view text) {
  ++line_no_;
  if (const auto hash = text.find('#'); hash != std::string_view::npos) text = text.substr(0, hash);
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return;
  const auto last = text.find_last_not_of(" \t\r");
  const std::string_view word = text.substr(first, last - first + 1);
  if (const std::optional<HeldPose> pose = parse_held_pose(word)) {
    on_pose_(*pose);
    return;
  }
  on_error_("line " + std::to_string(line_no_) + ": unknown pose '" + std::string(word) +
            "' (expected null, flat, fist or reach)");
}

PoseInputThread::PoseInputThread(int fd, PoseLineParser::OnPose on_pose, PoseLineParser::OnError on_error)
    : parser_(std::move(on_pose), std::move(on_error)), thread_([this, fd] { run(fd); }) {}

PoseInputThread::~PoseInputThread() {
  stop();
  if (thread_.joinable()) thread_.join();
}

void PoseInputThread::stop() { stop_.store(true); }

void PoseInputThread::run(int fd) {
  std::array<char, 256> buf{};
  while (!stop_.load()) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 50);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    if (r == 0) continue;
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) break;
    parser_.feed(std::string_view(buf.data(), static_cast<std::size_t>(n)));
  }
  parser_.finish();
  finished_.store(true);
}

}  // namespace graspd::drivers::sim
