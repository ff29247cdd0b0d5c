// ClipWriter: buffered, CRC-framed appends with a bounded sync interval and an atomic finish.
#include "recorder/clip_writer.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

namespace graspd::recorder {
namespace {

std::span<const std::uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace

ClipWriter::ClipWriter(FileSystem& fs, std::unique_ptr<FileSink> sink, std::string dir, std::string name,
                       ClipWriterOptions options)
    : fs_(fs), sink_(std::move(sink)), dir_(std::move(dir)), name_(std::move(name)), options_(options) {
  partial_path_ = dir_ + "/" + name_ + ".clip.partial";
  final_path_ = dir_ + "/" + name_ + ".clip";
  buffer_.reserve(options_.buffer_bytes + 4096);
  footer_.mutable_raw_count_by_device()->Resize(3, 0);
  committed_ = footer_;
}

core::Result<std::unique_ptr<ClipWriter>> ClipWriter::open(FileSystem& fs, const std::string& dir,
                                                           const std::string& name, const v1::ClipHeader& header,
                                                           core::Nanos now_ns, ClipWriterOptions options) {
  auto sink = fs.create(dir + "/" + name + ".clip.partial");
  if (!sink) return core::make_error(fmt::format("clip {}: {}", name, sink.error().message), sink.error().code);
  std::unique_ptr<ClipWriter> w(new ClipWriter(fs, std::move(*sink), dir, name, options));
  append_preamble(w->buffer_);
  w->last_sync_ns_ = now_ns;
  w->last_write_ns_ = now_ns;
  core::Status st = w->append(ChunkType::header, header, header.start_host_ns(), now_ns);
  if (st) st = w->flush(true, now_ns);
  if (st) {
    st = fs.sync_dir(dir);
    if (!st) st = w->fail(st.error());
  }
  if (!st) return st.error();
  return w;
}

ClipWriter::~ClipWriter() {
  if (finished_ || error_) return;
  (void)flush(false, last_sync_ns_);  // best effort, as a crash after the last write would leave it
  (void)sink_->close();
}

void ClipWriter::note_time(core::Nanos t_ns) {
  if (!have_time_) {
    footer_.set_first_ns(t_ns);
    footer_.set_last_ns(t_ns);
    have_time_ = true;
    return;
  }
  footer_.set_first_ns(std::min(footer_.first_ns(), t_ns));
  footer_.set_last_ns(std::max(footer_.last_ns(), t_ns));
}

namespace {

// Deterministic encoding (map entries in key order), so the same records always make the same clip bytes.
bool encode_deterministic(const google::protobuf::MessageLite& message, std::string& out) {
  out.clear();
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  const bool ok = message.SerializeToCodedStream(&coded);
  coded.Trim();
  return ok && !coded.HadError();
}

}  // namespace

core::Status ClipWriter::append(ChunkType type, const google::protobuf::MessageLite& message, core::Nanos t_ns,
                                core::Nanos now_ns, bool timed) {
  if (error_) return *error_;
  if (finished_) return core::make_error(fmt::format("clip {}: append after finish", name_));
  if (!encode_deterministic(message, scratch_) || scratch_.size() > kMaxChunkPayload) {
    return core::make_error(fmt::format("clip {}: {} record of {} bytes cannot be encoded (cap {})", name_,
                                        chunk_type_name(type), scratch_.size(), kMaxChunkPayload));
  }
  const std::uint64_t offset = file_bytes_ + buffer_.size();
  append_chunk(buffer_, type, as_bytes(scratch_));
  footer_.set_chunk_count(footer_.chunk_count() + 1);
  footer_.set_payload_bytes(footer_.payload_bytes() + scratch_.size());
  if (timed) note_time(t_ns);
  return after_append(type, offset, t_ns, now_ns);
}

core::Status ClipWriter::after_append(ChunkType type, std::uint64_t offset, core::Nanos t_ns, core::Nanos now_ns) {
  switch (type) {
    case ChunkType::header: footer_.set_header_offset(offset); break;
    case ChunkType::raw: footer_.set_raw_count(footer_.raw_count() + 1); break;
    case ChunkType::event:
      footer_.set_event_count(footer_.event_count() + 1);
      footer_.add_event_offsets(offset);
      break;
    case ChunkType::frame:
      if (footer_.frame_count() % options_.frame_index_stride == 0) {
        auto* e = footer_.add_frame_index();
        e->set_t_ns(t_ns);
        e->set_offset(offset);
      }
      footer_.set_frame_count(footer_.frame_count() + 1);
      break;
    case ChunkType::footer: break;
  }
  if (now_ns - last_sync_ns_ >= options_.sync_interval_ns) return flush(true, now_ns);
  if (buffer_.size() >= options_.buffer_bytes || now_ns - last_write_ns_ >= options_.write_interval_ns) {
    return flush(false, now_ns);
  }
  return core::ok_status();
}

core::Status ClipWriter::append_raw(const v1::RawChunk& raw, core::Nanos now_ns) {
  if (!error_ && !finished_) {
    const auto d = static_cast<int>(raw.device());
    if (d >= 0 && d < footer_.raw_count_by_device_size()) {
      footer_.set_raw_count_by_device(d, footer_.raw_count_by_device(d) + 1);
    }
    if (raw.startup()) footer_.set_startup_count(footer_.startup_count() + 1);
  }
  // A start-up copy keeps its original (earlier) host time but is no part of the take's own span.
  return append(ChunkType::raw, raw, raw.host_ns(), now_ns, !raw.startup());
}

core::Status ClipWriter::append_frame(const v1::ClipFrame& frame, core::Nanos now_ns) {
  return append(ChunkType::frame, frame, frame.t_ns(), now_ns);
}

core::Status ClipWriter::append_event(const v1::TrialEvent& event, core::Nanos now_ns) {
  return append(ChunkType::event, event, event.host_ns(), now_ns);
}

core::Status ClipWriter::tick(core::Nanos now_ns) {
  if (error_) return *error_;
  if (finished_) return core::ok_status();
  if (now_ns - last_sync_ns_ >= options_.sync_interval_ns) return flush(true, now_ns);
  if (now_ns - last_write_ns_ >= options_.write_interval_ns) return flush(false, now_ns);
  return core::ok_status();
}

core::Status ClipWriter::flush(bool sync, core::Nanos now_ns) {
  if (!buffer_.empty()) {
    const core::Status st = sink_->write(buffer_);
    if (!st) return fail(st.error());
    file_bytes_ += buffer_.size();
    buffer_.clear();
    committed_ = footer_;
  }
  last_write_ns_ = now_ns;
  if (sync) {
    const core::Status st = sink_->sync();
    if (!st) return fail(st.error());
    ++syncs_;
    last_sync_ns_ = now_ns;
  }
  return core::ok_status();
}

core::Result<std::string> ClipWriter::finish(v1::ClipStatus status, const std::string& status_text,
                                             core::Nanos now_ns) {
  if (error_) return *error_;
  if (finished_) return final_path_;
  footer_.set_status(status);
  footer_.set_status_text(status_text);
  core::Status st = write_footer(footer_, now_ns);
  if (!st) return st.error();
  finished_ = true;
  return final_path_;
}

core::Status ClipWriter::write_footer(const v1::ClipFooter& footer, core::Nanos now_ns) {
  scratch_.clear();
  footer.AppendToString(&scratch_);
  const std::uint64_t footer_offset = file_bytes_ + buffer_.size();
  footer_at_ = footer_offset;  // a failure from here on cuts the file back to before this footer
  append_chunk(buffer_, ChunkType::footer, as_bytes(scratch_));
  append_trailer(buffer_, footer_offset);
  core::Status st = flush(true, now_ns);
  if (!st) return st;
  st = sink_->close();
  if (st) st = fs_.rename(partial_path_, final_path_);
  if (st) sealed_failed_ = finished_renamed_ = true;  // in place under its final name: a failed fsync leaves it
  if (st) st = fs_.sync_dir(dir_);
  if (!st) return fail(st.error());
  return core::ok_status();
}

core::Status ClipWriter::fail(const core::Error& cause) {
  if (error_) return *error_;
  buffer_.clear();
  // Cut the file back to its last whole chunk, then try to close it as a failed clip. On a full disk the
  // footer often fits in the space the cut freed; if not, the .partial stays and `clip recover` reads it.
  // A footer already renamed into place (only the directory's fsync failed) stays where it is.
  // Without its header on disk (the first write failed) there is no clip to seal: the .partial stays, empty.
  const bool header_on_disk = committed_.chunk_count() > 0;
  // A footer whose write reached the kernel but whose fsync failed is cut off too: the FAILED one replaces it.
  if (!sealed_failed_ && footer_at_ && *footer_at_ < file_bytes_) file_bytes_ = *footer_at_;
  bool sealed = sealed_failed_ || (sink_->truncate(file_bytes_).ok() && header_on_disk);
  if (sealed && !sealed_failed_) {
    v1::ClipFooter footer = committed_;
    footer.set_status(v1::CLIP_STATUS_FAILED);
    footer.set_status_text(cause.message);
    scratch_.clear();
    footer.AppendToString(&scratch_);
    append_chunk(buffer_, ChunkType::footer, as_bytes(scratch_));
    append_trailer(buffer_, file_bytes_);
    const bool written = sink_->write(buffer_).ok() && sink_->sync().ok() && sink_->close().ok();
    sealed_failed_ = written && fs_.rename(partial_path_, final_path_).ok();
    sealed = sealed_failed_ && fs_.sync_dir(dir_).ok();
    buffer_.clear();
    if (!sealed_failed_) (void)sink_->truncate(file_bytes_);
  }
  (void)sink_->close();
  const std::string where =
      finished_renamed_ ? fmt::format("in place as {} (the directory's fsync failed after the rename)", final_path_)
      : sealed_failed_  ? fmt::format("closed as failed: {}", final_path_)
                        : fmt::format("kept as {} ({} bytes of whole chunks)", partial_path_, file_bytes_);
  error_ = core::make_error(fmt::format("clip {}: {}; trial failed, clip {}", name_, cause.message, where),
                            cause.code);
  return *error_;
}

}  // namespace graspd::recorder
