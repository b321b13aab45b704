#pragma once
// Reads the messages of a ROS 2 bag (rosbag2 storage `sqlite3`) without ROS: the `topics` table (id,
// name, type, serialization_format) and the `messages` table (topic_id, timestamp ns, data BLOB) of
// every *.db3 file of the bag directory, in file-name order and, inside a file, in timestamp order
// (ties by row id). The database is opened read-only and immutable (read-only shared folders work).
// Start-up/import tool code: open() returns an Error naming the file instead of throwing; the
// per-message callback gets a span valid only during the call. Not thread-safe.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

struct Rosbag2Topic {
  std::int64_t id = 0;
  std::string name;                  // "/velodyne_packets"
  std::string type;                  // "velodyne_msgs/msg/VelodyneScan"
  std::string serialization_format;  // "cdr"
  std::uint64_t message_count = 0;
};

struct Rosbag2Message {
  const Rosbag2Topic* topic = nullptr;
  Time log_time;                     // messages.timestamp (ns, recorder's clock)
  std::span<const std::byte> data;   // serialised message
};

class Rosbag2Reader {
 public:
  // `path` is a bag directory (all *.db3 files in it) or a single .db3 file. Error when there is no
  // .db3, a file is not an SQLite database or lacks the rosbag2 tables.
  static Result<std::unique_ptr<Rosbag2Reader>> open(const std::filesystem::path& path);
  ~Rosbag2Reader();
  Rosbag2Reader(const Rosbag2Reader&) = delete;
  Rosbag2Reader& operator=(const Rosbag2Reader&) = delete;

  // Topics of all files, merged by name (the type of the first file wins).
  const std::vector<Rosbag2Topic>& topics() const { return topics_; }
  const std::vector<std::filesystem::path>& files() const { return files_; }

  // Calls `on_message` for every message (of the listed topic names; all when empty).
  Result<void> for_each(const std::function<void(const Rosbag2Message&)>& on_message,
                        const std::vector<std::string>& topic_names = {});

 private:
  Rosbag2Reader() = default;
  std::vector<std::filesystem::path> files_;
  std::vector<Rosbag2Topic> topics_;
};

}  // namespace cairn::drivers
