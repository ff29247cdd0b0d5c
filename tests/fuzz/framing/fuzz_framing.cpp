// libFuzzer target for protocol/framing.hpp's FrameDecoder parsing graspd.v1.ClientMessage envelopes.
// Input: byte 0 = control (bits 0..3: how many piece-size bytes follow; bit 4: a 64-byte frame cap instead of
// kMaxFrameBytes), then the piece sizes (each 1..256), then the stream. The stream is decoded fed whole and fed
// in those pieces (cycled). Invariants (checked with __builtin_trap): both give the same frames and the same final
// status; the decoder never reports more consumed than fed and consumed + buffered = fed until it fails; each
// frame's offset is where the previous one ended; a decoded envelope re-encodes to a frame that decodes the same.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <google/protobuf/stubs/logging.h>

#include "graspd/v1/graspd.pb.h"
#include "protocol/framing.hpp"

namespace pr = graspd::protocol;
namespace v1 = graspd::v1;

namespace {

void require(bool ok) {
  if (!ok) __builtin_trap();
}

struct Event {
  pr::DecodeStatus status;
  std::size_t frame_bytes;
  std::uint64_t offset;
  std::string body;  // the envelope re-serialised (frames only)
  bool operator==(const Event&) const = default;
};

struct Run {
  std::vector<Event> events;  // frames, then at most one fatal status
  pr::DecodeStatus last = pr::DecodeStatus::need_more;
  std::uint64_t consumed = 0;
  bool mid_frame = false;
};

// Re-serialising may grow a message (e.g. a negative int32 sent as a 5-byte varint), so the cap here is its size.
void check_roundtrip(const v1::ClientMessage& m) {
  const std::size_t cap = m.ByteSizeLong();
  std::string framed;
  require(static_cast<bool>(pr::encode_frame(m, framed, cap)));
  pr::FrameDecoder again(cap);
  again.feed(framed.data(), framed.size());
  v1::ClientMessage back;
  const pr::DecodeResult r = again.next(back);
  require(r.status == pr::DecodeStatus::frame && r.offset == 0 && again.consumed() == framed.size());
  require(back.SerializeAsString() == m.SerializeAsString() && back.body_case() == m.body_case());
}

// Calls next() until need_more or a fatal status; returns false once the decoder has failed.
bool drain(pr::FrameDecoder& dec, std::size_t cap, std::uint64_t fed, Run& run) {
  for (;;) {
    v1::ClientMessage m;
    const std::uint64_t before = dec.consumed();
    const pr::DecodeResult r = dec.next(m);
    require(dec.consumed() <= fed && r.offset == before);
    (void)r.message();
    (void)pr::to_string(r.status);
    if (r.status == pr::DecodeStatus::need_more) {
      require(dec.consumed() + dec.buffered() == fed);
      return true;
    }
    if (r.status == pr::DecodeStatus::frame) {
      require(r.frame_bytes <= cap && dec.consumed() > before);
      (void)v1::ClientMessage::descriptor()->FindFieldByNumber(static_cast<int>(m.body_case()));
      check_roundtrip(m);
      run.events.push_back({r.status, r.frame_bytes, r.offset, m.SerializeAsString()});
      continue;
    }
    if (r.status == pr::DecodeStatus::oversize) require(r.frame_bytes > cap);
    run.events.push_back({r.status, r.frame_bytes, r.offset, {}});
    run.last = r.status;
    // A failed decoder stays failed, whatever else arrives.
    v1::ClientMessage ignored;
    dec.feed(std::span<const std::uint8_t>());
    require(dec.next(ignored).status == r.status);
    return false;
  }
}

Run decode(std::span<const std::uint8_t> stream, std::span<const std::uint8_t> pieces, std::size_t cap) {
  pr::FrameDecoder dec(cap);
  require(dec.max_bytes() == cap);
  Run run;
  std::uint64_t fed = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < stream.size();) {
    const std::size_t want = pieces.empty() ? stream.size() : std::size_t{pieces[k++ % pieces.size()]} + 1;
    const std::size_t n = std::min(want, stream.size() - i);
    dec.feed(stream.subspan(i, n));
    fed += n;
    i += n;
    if (!drain(dec, cap, fed, run)) break;
    (void)dec.pending_frame_bytes();
  }
  run.consumed = dec.consumed();
  run.mid_frame = run.last == pr::DecodeStatus::need_more && dec.mid_frame();
  return run;
}

}  // namespace

// protobuf logs every invalid UTF-8 string it rejects; that is expected here and only slows the fuzzer.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t n_pieces = data[0] & 0x0f;
  const std::size_t cap = (data[0] & 0x10) != 0 ? 64 : pr::kMaxFrameBytes;
  if (size < 1 + n_pieces) return 0;
  const std::span<const std::uint8_t> pieces(data + 1, n_pieces);
  const std::span<const std::uint8_t> stream(data + 1 + n_pieces, size - 1 - n_pieces);

  const Run whole = decode(stream, {}, cap);
  const Run split = decode(stream, pieces, cap);
  require(whole.events == split.events);
  require(whole.last == split.last && whole.consumed == split.consumed && whole.mid_frame == split.mid_frame);
  require(whole.consumed <= stream.size());
  return 0;
}
