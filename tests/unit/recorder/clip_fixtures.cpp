// Recorder test fixtures: synthetic records, temp dirs, the error-injecting file system.
#include "tests/unit/recorder/clip_fixtures.hpp"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "recorder/clip_writer.hpp"

namespace graspd::recorder::testing {

v1::ClipHeader make_header(const std::string& name, std::int64_t start_ns) {
  v1::ClipHeader h;
  h.set_format_version(1);
  h.set_subject_id("S01");
  h.set_subject_toml("[subject]\nid = \"S01\"\nhand = \"right\"\n");
  h.mutable_calibration()->set_upper_arm_m(0.30);
  h.mutable_calibration()->set_forearm_m(0.25);
  h.set_object_name("cup");
  for (double v : {0.45, 0.10, 0.95}) h.add_object_center_m(v);
  for (double v : {0.08, 0.08, 0.12}) h.add_object_size_m(v);
  h.set_angle_deg(30.0);
  h.set_attempt(4);
  auto* glove = h.add_devices();
  glove->set_device(v1::CLIP_DEVICE_CYBERGLOVE);
  glove->set_name("cyberglove");
  glove->set_port("/dev/ttyUSB0");
  (*glove->mutable_options())["sensors"] = "22";
  h.set_software_version("test");
  h.set_start_host_ns(start_ns);
  h.set_session_id("session-1");
  h.set_trial_id(name);
  h.set_clip_name(name);
  return h;
}

v1::ClipFrame make_frame(std::uint64_t i, std::int64_t t_ns) {
  v1::ClipFrame f;
  const double x = static_cast<double>(i);
  f.set_t_ns(t_ns);
  for (int k = 0; k < 3; ++k) {
    f.add_shoulder(0.0 + k);
    f.add_elbow(0.1 * k + x * 1e-4);
    f.add_wrist(0.2 * k + x * 2e-4);
  }
  for (int k = 0; k < 15; ++k) f.add_fingertips(0.01 * k + x * 1e-5);
  for (int k = 0; k < 9; ++k) f.add_palm(0.02 * k - x * 1e-5);
  for (int k = 0; k < 22; ++k) f.add_hand_rad(0.05 * k + static_cast<double>(i % 100) * 1e-3);
  f.set_cf(static_cast<double>(i % 1000) / 1000.0);
  f.set_stale(i % 97 == 0);
  return f;
}

v1::RawChunk raw_chunk(v1::ClipDevice device, v1::RawDirection dir, std::int64_t host_ns, const std::string& data) {
  v1::RawChunk r;
  r.set_device(device);
  r.set_direction(dir);
  r.set_host_ns(host_ns);
  r.set_data(data);
  return r;
}

v1::RawChunk make_raw(v1::ClipDevice device, std::uint64_t i, std::int64_t host_ns) {
  std::string bytes(device == v1::CLIP_DEVICE_CYBERGLOVE ? 24 : 22, '\0');
  for (std::size_t k = 0; k < bytes.size(); ++k) bytes[k] = static_cast<char>((i * 31 + k) & 0xFF);
  return raw_chunk(device, v1::RAW_DIRECTION_FROM_DEVICE, host_ns, bytes);
}

v1::TrialEvent make_event(v1::TrialEventKind kind, std::int64_t host_ns, const std::string& text) {
  v1::TrialEvent e;
  e.set_kind(kind);
  e.set_host_ns(host_ns);
  e.set_text(text);
  return e;
}

std::vector<std::uint8_t> small_clip_bytes() {
  TempDir dir;
  auto w = ClipWriter::open(PosixFileSystem::instance(), dir.path(), "small", make_header("small", 1000), 1000);
  if (!w) throw std::runtime_error(w.error().message);
  auto& writer = **w;
  std::int64_t t = 1000;
  (void)writer.append_event(make_event(v1::TRIAL_EVENT_START, t, "start"), t);
  for (std::uint64_t i = 0; i < 4; ++i) {
    t += 1'000'000;
    if (i < 3) (void)writer.append_raw(make_raw(v1::CLIP_DEVICE_CYBERGLOVE, i, t), t);
    (void)writer.append_frame(make_frame(i, t), t);
  }
  (void)writer.append_event(make_event(v1::TRIAL_EVENT_STOP, t, "stop"), t);
  auto path = writer.finish(v1::CLIP_STATUS_COMPLETE, "", t);
  if (!path) throw std::runtime_error(path.error().message);
  auto data = read_whole_file(*path);
  if (!data) throw std::runtime_error(data.error().message);
  return *data;
}

TempDir::TempDir() {
  char tmpl[] = "/tmp/graspd-recorder-XXXXXX";
  if (::mkdtemp(tmpl) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

bool file_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

class FaultySink final : public FileSink {
 public:
  FaultySink(FaultyFileSystem& fs, std::unique_ptr<FileSink> inner) : fs_(fs), inner_(std::move(inner)) {}
  const std::string& path() const override { return inner_->path(); }

  core::Status write(std::span<const std::uint8_t> bytes) override {
    const std::uint64_t room = fs_.hit_full() && fs_.full_is_sticky ? 0 : fs_.budget_bytes() - std::min(fs_.budget_bytes(), fs_.used());
    if (bytes.size() <= room) return commit(bytes);
    (void)commit(bytes.first(room));
    fs_.set_hit_full();
    return core::make_error("write to " + path() + ": " + errno_text(ENOSPC), ENOSPC);
  }
  core::Status sync() override {
    if (fs_.fail_sync) return core::make_error("fsync " + path() + ": " + errno_text(EIO), EIO);
    fs_.count_sync();
    return inner_->sync();
  }
  core::Status truncate(std::uint64_t size) override {
    const core::Status st = inner_->truncate(size);
    if (st && size < size_) {
      fs_.used_ref() -= size_ - size;
      size_ = size;
    }
    return st;
  }
  core::Status close() override { return inner_->close(); }

 private:
  core::Status commit(std::span<const std::uint8_t> bytes) {
    const core::Status st = inner_->write(bytes);
    if (st) {
      fs_.used_ref() += bytes.size();
      size_ += bytes.size();
    }
    return st;
  }

  FaultyFileSystem& fs_;
  std::unique_ptr<FileSink> inner_;
  std::uint64_t size_ = 0;
};

}  // namespace

core::Result<std::unique_ptr<FileSink>> FaultyFileSystem::create(const std::string& path) {
  auto inner = PosixFileSystem::instance().create(path);
  if (!inner) return inner.error();
  return std::unique_ptr<FileSink>(std::make_unique<FaultySink>(*this, std::move(*inner)));
}

core::Status FaultyFileSystem::rename(const std::string& from, const std::string& to) {
  if (fail_rename) return core::make_error("rename " + from + ": " + errno_text(EIO), EIO);
  return PosixFileSystem::instance().rename(from, to);
}

core::Status FaultyFileSystem::sync_dir(const std::string& dir) { return PosixFileSystem::instance().sync_dir(dir); }

core::Status FaultyFileSystem::remove(const std::string& path) { return PosixFileSystem::instance().remove(path); }

}  // namespace graspd::recorder::testing
