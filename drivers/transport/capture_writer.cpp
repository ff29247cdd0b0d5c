// CaptureWriter: appends capture chunks to a file as they happen, flushed per chunk (see capture_writer.hpp).
#include "drivers/transport/capture_writer.hpp"

#include <cerrno>
#include <cstring>

namespace graspd::drivers::transport {
namespace {

core::Error file_error(const std::string& path, const char* step, int e) {
  return core::make_error("capture " + path + ": " + step + ": " + std::strerror(e), e);
}

}  // namespace

core::Result<std::unique_ptr<CaptureWriter>> CaptureWriter::open(const std::string& path, CaptureHeader header,
                                                                 const core::Clock& clock) {
  const core::Nanos start = clock.now_ns();
  if (!header.get("host_start_ns")) header.set("host_start_ns", std::to_string(start));
  std::FILE* f = std::fopen(path.c_str(), "we");
  if (!f) return file_error(path, "open for writing", errno);
  const std::string text = format_capture_header(header);
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0) {
    const int e = errno;
    std::fclose(f);
    return file_error(path, "write header", e);
  }
  return std::unique_ptr<CaptureWriter>(new CaptureWriter(path, f, clock, start));
}

CaptureWriter::CaptureWriter(std::string path, std::FILE* file, const core::Clock& clock, core::Nanos start_ns)
    : path_(std::move(path)), file_(file), clock_(clock), start_ns_(start_ns) {}

CaptureWriter::~CaptureWriter() { (void)close(); }

core::Status CaptureWriter::append(Direction dir, std::span<const std::uint8_t> bytes) {
  return append_at(dir, bytes, clock_.now_ns());
}

core::Status CaptureWriter::append_at(Direction dir, std::span<const std::uint8_t> bytes, core::Nanos host_ns) {
  if (!file_) return core::make_error("capture " + path_ + ": append: writer is closed", EBADF);
  if (bytes.empty()) return core::ok_status();
  core::Nanos t = host_ns - start_ns_;
  if (t < 0) t = 0;
  if (t < last_t_ns_) t = last_t_ns_;
  // Microseconds in the file: keep the clamp consistent with what will be read back.
  t -= t % core::kNsPerUs;
  last_t_ns_ = t;
  CaptureChunk chunk;
  chunk.t_ns = t;
  chunk.dir = dir;
  chunk.bytes.assign(bytes.begin(), bytes.end());
  const std::string line = format_capture_chunk(chunk);
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0) {
    return file_error(path_, ("append chunk " + std::to_string(chunks_ + 1)).c_str(), errno);
  }
  ++chunks_;
  return core::ok_status();
}

core::Status CaptureWriter::close() {
  if (!file_) return core::ok_status();
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) return file_error(path_, "close", errno);
  return core::ok_status();
}

}  // namespace graspd::drivers::transport
