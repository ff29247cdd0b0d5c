// CyberGlove wire codec (docs/device-cyberglove.md): an incremental, resynchronising decoder of records and command
// replies, and the encoder beside it (used by the emulator, the tests and the fixture writer). Pure: no I/O, no
// clock, no allocation once constructed.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace graspd::drivers::cyberglove {

inline constexpr std::size_t kMaxSensors = 24;         // room for 22 (+ the mask's 23 slots)
inline constexpr std::size_t kHiresSensors = 22;       // CyberGlove III high-resolution stream
inline constexpr std::size_t kHiresRecordBytes = 61;   // 13 time chars + 'S' + 44 + CR LF NUL
inline constexpr std::size_t kHiresTimeChars = 13;     // "HH:MM:SS:FF:n"
inline constexpr std::size_t kMaxTextReply = 1024;     // longest `?i` reply accepted
inline constexpr std::uint8_t kCtrlC = 0x03;
inline constexpr std::uint8_t kCtrlR = 0x12;
inline constexpr std::uint8_t kHiresPrefix = '1';

// What each record carries: the options in effect while the glove streams.
struct RecordFormat {
  int sensors = 22;        // reported sensors (`?N`), 1..24
  bool timestamp = false;  // D 1: 5-byte timestamp
  bool status = false;     // U 1: status byte
  bool hires = false;      // CyberGlove III 61-byte records (sensors is then 22)

  std::size_t record_bytes() const;  // without an error pair
};

struct GloveStatus {
  bool plugged = false;       // bit 0
  bool wrist_switch = false;  // bit 1
  bool light = false;         // bit 2
};

// One decoded data record.
struct Record {
  char kind = 'S';                           // 'S' (streamed) or 'G' (polled)
  std::uint8_t count = 0;                    // entries used in raw
  std::array<std::uint16_t, kMaxSensors> raw{};
  std::optional<std::uint32_t> ticks;        // 115200 Hz timer, escape undone
  std::optional<GloveStatus> status;
  std::uint8_t status_byte = 0;              // as sent (valid when status)
  char error = 0;                            // code after 'e' ('s', 'g', ...), 0 when none
  std::array<char, kHiresTimeChars> timecode{};  // hires only: "HH:MM:SS:FF:n"
  std::uint64_t offset = 0;                  // stream offset of the lead byte

  std::span<const std::uint16_t> values() const { return {raw.data(), count}; }
};

enum class ReplyKind {
  echo,     // a set command's letter, NUL
  query,    // '?' letter value-bytes NUL
  error,    // 'e' code NUL
  info,     // '?i' text NUL
  stop,     // 03 00 (Ctrl-C)
  restart,  // 12 0D 0A 00 (Ctrl-R)
  hires_ack // '1' letter CR NUL (CyberGlove III `1xx` commands; L confidence)
};
const char* to_string(ReplyKind kind);

struct Reply {
  ReplyKind kind = ReplyKind::echo;
  std::uint8_t letter = 0;               // echo/query/hires_ack: the command letter; error: the code
  std::span<const std::uint8_t> value;   // query value bytes, or info text; valid until the next decoder call
  std::uint64_t offset = 0;
};

enum class EventKind { none, record, reply };

struct Event {
  EventKind kind = EventKind::none;
  Record record;  // when kind == record
  Reply reply;    // when kind == reply
};

struct DecoderCounters {
  std::uint64_t bytes = 0;            // bytes fed
  std::uint64_t records = 0;          // good data records
  std::uint64_t replies = 0;          // command replies
  std::uint64_t discarded_bytes = 0;  // bytes that belonged to no frame
  std::uint64_t bad_records = 0;      // frames that started where one was due and failed (wrong length, 0 byte)
  std::uint64_t resyncs = 0;          // runs of discarded bytes (each a loss and regain of sync)
};

// The reply the driver waits for. `command` is the byte sent (`?` for queries, a set letter, 0x03, 0x12, '1').
struct Expectation {
  std::uint8_t command = 0;  // 0 = streaming: records only
  std::uint8_t letter = 0;   // for '?' and '1': the query / hires letter
};

// Value bytes of a `?X` reply; -1 for variable length (NUL-terminated text).
int query_value_bytes(std::uint8_t letter);
bool is_known_error_code(std::uint8_t code);

// Incremental decoder (gpsd's lexer idea): a ground state that looks for a frame start allowed in the current
// expectation, a stash for the partial frame, and on any failure a rescan from the byte after the failed start.
// Frames are accepted only at their exact length: records as lead + RecordFormat bytes (+ 2 for an error pair)
// ending in NUL with no 0 sensor byte; hires records by their full 61-byte pattern.
class Decoder {
 public:
  explicit Decoder(RecordFormat format = {});

  void set_format(RecordFormat format);  // also resets the partial frame
  const RecordFormat& format() const { return format_; }
  // Streaming mode: only data records (and the 03 00 / error frames that can end a stream).
  void expect_records() { expect_ = {}; }
  // Waits for the reply to `command` (records are still recognised: a glove may be streaming).
  void expect_reply(std::uint8_t command, std::uint8_t letter = 0) { expect_ = {command, letter}; }
  const Expectation& expectation() const { return expect_; }

  // Consumes bytes from `in` until one event is complete or `in` is used up; returns the bytes consumed.
  // `out.kind` is none when no event completed. Call again with the rest.
  std::size_t next(std::span<const std::uint8_t> in, Event& out);
  // Ends the stream: a partial frame still stashed counts as discarded.
  void finish();
  void reset();  // drops the partial frame and the expectation (counters kept)

  const DecoderCounters& counters() const { return counters_; }

 private:
  enum class Frame { none, record, hires, echo, query, error, info, stop, restart, hires_ack };
  bool step(std::uint8_t b, Event& out);  // true when an event completed
  Frame frame_for_lead(std::uint8_t b) const;
  bool accept_byte(std::uint8_t b);        // false: the candidate failed
  bool frame_complete(Event& out);         // after accept_byte: fills out when done
  bool record_complete(const std::uint8_t* frame, std::size_t len, Event& out);
  std::size_t fast_record(const std::uint8_t* p, std::size_t avail, Event& out);  // 0 = take the byte path
  bool hires_complete(Event& out);
  void fail_candidate();
  void discard(std::uint64_t n);
  void mark_in_sync();

  RecordFormat format_;
  Expectation expect_;
  DecoderCounters counters_;
  Frame frame_ = Frame::none;
  std::size_t want_ = 0;           // expected frame length (0 = until NUL)
  std::size_t len_ = 0;            // bytes stashed
  std::uint64_t start_offset_ = 0; // stream offset of stash_[0]
  std::uint64_t offset_ = 0;       // stream offset of the next byte fed
  bool at_boundary_ = true;        // the next byte is where a frame is due (start, after a frame or a NUL)
  bool candidate_at_boundary_ = false;
  bool discarding_ = false;        // inside a run of discarded bytes
  std::array<std::uint8_t, kMaxTextReply + 8> stash_{};
  std::array<std::uint8_t, kMaxTextReply + 8> rescan_{};  // bytes to feed again after a failed candidate
  std::size_t rescan_len_ = 0;
  std::size_t rescan_pos_ = 0;
  std::uint64_t rescan_offset_ = 0;
};

// 32-bit 115200 Hz glove ticks -> int64 ns since the first tick seen, across wraps (a step back of less than
// half the range is taken as a step back).
class TickClock {
 public:
  static constexpr std::int64_t kHz = 115'200;
  std::int64_t unwrap(std::uint32_t ticks);  // extended tick count
  std::int64_t to_ns(std::uint32_t ticks);   // ns of the extended count (counting from tick 0, not from first)
  static std::int64_t ticks_to_ns(std::int64_t ticks);
  void reset() { started_ = false; }

 private:
  bool started_ = false;
  std::uint32_t last_ = 0;
  std::int64_t extended_ = 0;
};

// ---- encoder -------------------------------------------------------------------------------------------------

// How the timestamp escape is written (to produce every case a real box may send).
struct TimestampStyle {
  bool top_bit = true;            // flag byte bit 7 (documented 1, seen 0)
  std::uint8_t placeholder = 0x01; // what a zero count byte is sent as (non-zero)
};

struct RecordSpec {
  char kind = 'S';
  std::vector<std::uint16_t> raw;
  std::optional<std::uint32_t> ticks;
  std::optional<GloveStatus> status;
  char error = 0;
  TimestampStyle style;
  std::string timecode = "00:00:00:00:0";  // hires only
};

std::uint8_t encode_status(const GloveStatus& s);
GloveStatus decode_status(std::uint8_t b);
// Appends one record in `format` (raw.size() must equal format.sensors; hires: 22 values, 12-bit).
void encode_record(std::vector<std::uint8_t>& out, const RecordFormat& format, const RecordSpec& spec);
void encode_echo(std::vector<std::uint8_t>& out, std::uint8_t letter);
void encode_query_reply(std::vector<std::uint8_t>& out, std::uint8_t letter, std::span<const std::uint8_t> value);
void encode_error(std::vector<std::uint8_t>& out, std::uint8_t code);
void encode_info(std::vector<std::uint8_t>& out, const std::string& text);  // '?i' CR LF text NUL
void encode_stop_reply(std::vector<std::uint8_t>& out);                       // 03 00
void encode_restart_reply(std::vector<std::uint8_t>& out);                    // 12 0D 0A 00
void encode_hires_ack(std::vector<std::uint8_t>& out, std::uint8_t letter);   // '1' letter CR NUL

// Commands (host -> glove), binary forms.
std::vector<std::uint8_t> command_period(std::uint16_t w1, std::uint16_t w2);  // T w1 w2, big-endian
std::vector<std::uint8_t> command_flag(std::uint8_t letter, bool on);          // F/U/D/L b
std::vector<std::uint8_t> command_mask(std::uint32_t mask);                    // M m0 m1 m2, LSB first
std::vector<std::uint8_t> command_query(std::uint8_t letter);                  // ? X
// Period words for a rate (w1·w2/115200 s), e.g. 100 Hz -> (1152, 1).
std::pair<std::uint16_t, std::uint16_t> period_words_for_hz(double hz);
std::int64_t period_ns(std::uint16_t w1, std::uint16_t w2);

}  // namespace graspd::drivers::cyberglove
