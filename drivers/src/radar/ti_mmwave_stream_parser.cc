#include "cairn/drivers/radar/ti_mmwave_stream_parser.h"

#include <algorithm>
#include <numeric>

#include "radar_bytes.h"

namespace cairn::drivers {

std::uint64_t TiMmwaveStreamCounters::total_rejected() const {
  return std::accumulate(rejected.begin() + 1, rejected.end(), std::uint64_t{0});
}

TiMmwaveStreamParser::TiMmwaveStreamParser(TiMmwaveStreamOptions options) : options_(options) {
  buffer_.reserve(options_.decoder.max_frame_bytes + 4096);
}

void TiMmwaveStreamParser::push(std::span<const std::byte> chunk, Time receive_time) {
  if (chunk.empty()) return;
  // Compact before growing: consumed bytes are dropped once they are the larger part.
  if (start_ > 0 && start_ >= buffer_.size() - start_) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), chunk.begin(), chunk.end());
  counters_.bytes_in += chunk.size();
  chunks_.push_back({counters_.bytes_in, receive_time});
}

void TiMmwaveStreamParser::discard(std::size_t n, bool garbage) {
  start_ += n;
  start_offset_ += n;
  scanned_ = 0;
  if (garbage) counters_.garbage_bytes += n;
  while (!chunks_.empty() && chunks_.front().end_offset <= start_offset_) chunks_.pop_front();
}

Time TiMmwaveStreamParser::frame_start_time(std::uint64_t frame_start, std::uint64_t frame_end) const {
  for (const Chunk& c : chunks_) {
    if (c.end_offset < frame_end) continue;
    if (options_.baud_rate <= 0) return c.receive_time;
    const auto bytes_since_start = static_cast<std::int64_t>(c.end_offset - frame_start);
    return c.receive_time - Duration::nanoseconds(bytes_since_start * 10 * 1'000'000'000LL / options_.baud_rate);
  }
  return chunks_.empty() ? Time() : chunks_.back().receive_time;
}

const TiMmwaveFrame* TiMmwaveStreamParser::next() {
  const auto magic = std::span<const std::byte>(kTiMmwaveMagicWord);
  for (;;) {
    const std::span<const std::byte> avail(buffer_.data() + start_, buffer_.size() - start_);
    const auto it = std::search(avail.begin(), avail.end(), magic.begin(), magic.end());
    if (it == avail.end()) {
      // Keep a tail that may be the beginning of a magic word split across chunks.
      const std::size_t keep = std::min(avail.size(), magic.size() - 1);
      discard(avail.size() - keep, true);
      return nullptr;
    }
    const auto skip = static_cast<std::size_t>(it - avail.begin());
    if (skip > 0) {
      discard(skip, true);
      continue;
    }
    if (avail.size() < kTiMmwaveHeaderBytes) return nullptr;
    TiMmwaveFrameHeader h;
    (void)decode_ti_mmwave_header(avail, h);
    const auto& dopt = options_.decoder;
    auto reject = [&](TiMmwaveFrameStatus s) {
      ++counters_.rejected[static_cast<std::size_t>(s)];
      discard(1, true);  // resume the search inside this frame: a real frame may start there
    };
    if (h.total_packet_length_bytes < kTiMmwaveHeaderBytes || h.total_packet_length_bytes > dopt.max_frame_bytes) {
      reject(TiMmwaveFrameStatus::kBadTotalLength);
      continue;
    }
    // A magic word inside the claimed length means this frame lost bytes: drop it as soon as seen.
    const std::size_t look = std::min<std::size_t>(avail.size(), h.total_packet_length_bytes);
    // Resume where the previous call stopped (minus a possibly split magic word): linear in the frame.
    const std::size_t from = std::max<std::size_t>(1, scanned_ > magic.size() ? scanned_ - magic.size() + 1 : 1);
    const auto look_end = avail.begin() + static_cast<std::ptrdiff_t>(look);
    const auto inner = std::search(avail.begin() + static_cast<std::ptrdiff_t>(std::min(from, look)), look_end,
                                   magic.begin(), magic.end());
    scanned_ = look;
    if (inner != look_end) {
      ++counters_.truncated_frames;
      discard(static_cast<std::size_t>(inner - avail.begin()), true);
      continue;
    }
    if (avail.size() < h.total_packet_length_bytes) return nullptr;

    const Time t = frame_start_time(start_offset_, start_offset_ + h.total_packet_length_bytes);
    const TiMmwaveFrameStatus s = decode_ti_mmwave_frame(avail, t, frame_, dopt);
    if (s != TiMmwaveFrameStatus::kOk) {
      reject(s);
      continue;
    }
    discard(h.total_packet_length_bytes, false);
    ++counters_.frames;
    if (have_last_frame_number_ && h.frame_number != last_frame_number_ + 1) {
      ++counters_.frame_number_gaps;
      if (h.frame_number > last_frame_number_) counters_.missed_frames += h.frame_number - last_frame_number_ - 1;
    }
    have_last_frame_number_ = true;
    last_frame_number_ = h.frame_number;
    return &frame_;
  }
}

}  // namespace cairn::drivers
