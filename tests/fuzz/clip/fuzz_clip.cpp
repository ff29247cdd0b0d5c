// libFuzzer target for the clip reader: any bytes through the chunk walker, the record checks, recovery and the
// exports must neither crash nor read out of bounds, and a recovered clip must always verify complete.
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "recorder/clip_export.hpp"
#include "recorder/clip_format.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/clip_recover.hpp"

namespace rec = graspd::recorder;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> file(data, size);
  rec::ChunkReader reader(file);
  std::uint64_t last_end = 0;
  while (auto c = reader.next()) {
    if (c->end() > size || c->offset < last_end) std::abort();
    last_end = c->end();
  }
  (void)rec::find_footer(file);

  std::vector<graspd::v1::ClipFrame> frames;
  rec::ScanVisitors visit;
  visit.on_frame = [&](const graspd::v1::ClipFrame& f, std::uint64_t) {
    if (frames.size() < 64) frames.push_back(f);
  };
  const rec::ClipScan scan = rec::scan_clip(file, visit);
  if (scan.good_end > size) std::abort();
  (void)rec::clip_state(scan);

  auto recovered = rec::recover_clip_bytes(file);
  if (recovered) {
    const rec::ClipScan again = rec::scan_clip(recovered->bytes);
    if (!again.complete() || again.index.frame_count() != scan.index.frame_count()) std::abort();
  }
  std::ostringstream sink;
  rec::write_csv(sink, frames);
  rec::write_bvh(sink, frames);
  return 0;
}
