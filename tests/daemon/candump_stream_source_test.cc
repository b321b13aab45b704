// The live candump-stream CAN source (can.candump_stream): lines written to a FIFO arrive as one packet
// slot per frame holding the struct can_frame bytes SocketCAN would deliver, stamped with the host
// receive time; a bad line is counted, never delivered; a missing path is refused at start-up.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/device_source.h"
#include "cairn/daemon/raw_packet_fanout.h"
#include "cairn/drivers/can/can_frame.h"

namespace cairn::daemon {
namespace {

namespace fs = std::filesystem;

SourceOptions candump_source(const fs::path& path) {
  SourceOptions o;
  o.name = "tracks";
  o.device = DeviceKind::kCanopenTrackEncoders;
  o.transport = TransportKind::kCan;
  o.can.candump_stream_path = path.string();
  return o;
}

TEST(CandumpStreamSource, EachLineIsOneSocketCanFrameSlotAndBadLinesAreCounted) {
  const fs::path dir = fs::temp_directory_path() / ("cairn_candump_source_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path fifo = dir / "tracks.candump";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);

  PacketPool pool("tracks", 16, 80);
  RawPacketFanout fanout(pool);
  BoundedQueue queue("tracks->decode", 16, QueueOverflowPolicy::kNeverDrop);
  fanout.add_consumer(queue);
  SourceCounters counters;
  const SourceOptions options = candump_source(fifo);
  std::unique_ptr<DeviceSource> source = open_device_source(options, {0}, fanout, counters, 0);
  std::atomic<bool> stop{false};
  const Time before = monotonic_now();
  source->start(stop);

  const int writer = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
  ASSERT_GE(writer, 0);
  const std::string part1 = "(1700000000.000000) can0 080#\n(1700000000.000100) can0 181#E803";
  const std::string part2 = "0000F4010000\nnot a candump line\n(1700000000.100000) can0 701#05\n";
  ASSERT_EQ(::write(writer, part1.data(), part1.size()), static_cast<ssize_t>(part1.size()));
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  ASSERT_EQ(::write(writer, part2.data(), part2.size()), static_cast<ssize_t>(part2.size()));

  std::vector<std::uint32_t> ids;
  std::vector<std::uint32_t> sizes;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (ids.size() < 3 && std::chrono::steady_clock::now() < deadline) {
    const std::optional<std::uint32_t> handle = queue.pop();
    if (!handle) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    const PacketSlot& slot = pool.slot(*handle);
    sizes.push_back(slot.size);
    const auto frame = drivers::decode_wire_frame(std::span<const std::byte>(slot.data, slot.size));
    ids.push_back(frame.ok() ? frame->id : 0xFFFFFFFFU);
    EXPECT_GE(slot.receive_time, before) << "not the host receive time";
    EXPECT_LE(slot.receive_time, monotonic_now());
    queue.complete();
    pool.release(*handle);
  }
  stop.store(true);
  source->join();
  ::close(writer);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x080, 0x181, 0x701}));
  EXPECT_EQ(sizes, (std::vector<std::uint32_t>{16, 16, 16}));
  EXPECT_EQ(counters.packets.load(), 3U);
  EXPECT_EQ(counters.malformed.load(), 1U);
  fs::remove_all(dir);
}

TEST(CandumpStreamSource, MissingPathNamesTheSourceAndThePath) {
  const SourceOptions options = candump_source("/run/cairn-test-missing/tracks.candump");
  PacketPool pool("tracks", 4, 80);
  RawPacketFanout fanout(pool);
  SourceCounters counters;
  try {
    (void)open_device_source(options, {0}, fanout, counters, 0);
    ADD_FAILURE() << "a missing candump stream was opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("source 'tracks': candump stream /run/cairn-test-missing/tracks.candump"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cairn::daemon
