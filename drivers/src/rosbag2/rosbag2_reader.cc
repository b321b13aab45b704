#include "cairn/drivers/rosbag2/rosbag2_reader.h"

#include <sqlite3.h>

#include <algorithm>
#include <map>
#include <system_error>

#include <fmt/format.h>

namespace cairn::drivers {
namespace {

struct Database {
  sqlite3* db = nullptr;
  ~Database() { sqlite3_close(db); }
};

struct Statement {
  sqlite3_stmt* stmt = nullptr;
  ~Statement() { sqlite3_finalize(stmt); }
};

std::string column_text(sqlite3_stmt* s, int i) {
  const unsigned char* t = sqlite3_column_text(s, i);
  return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
}

Result<void> open_database(const std::filesystem::path& file, Database& d) {
  // immutable=1: no locking and no journal files, so bags on read-only media open too.
  const std::string uri = "file:" + file.string() + "?immutable=1";
  if (sqlite3_open_v2(uri.c_str(), &d.db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) != SQLITE_OK) {
    return Error{fmt::format("rosbag2: cannot open {}: {}", file.string(), d.db ? sqlite3_errmsg(d.db) : "out of memory")};
  }
  return {};
}

Result<void> prepare(Database& d, const std::filesystem::path& file, const char* sql, Statement& s) {
  if (sqlite3_prepare_v2(d.db, sql, -1, &s.stmt, nullptr) != SQLITE_OK) {
    return Error{fmt::format("rosbag2: {} is not a rosbag2 sqlite3 bag ({})", file.string(), sqlite3_errmsg(d.db))};
  }
  return {};
}

// Topics of one file: id → (name, type, format, count).
Result<std::vector<Rosbag2Topic>> file_topics(Database& d, const std::filesystem::path& file) {
  Statement s;
  if (auto r = prepare(d, file,
                       "SELECT t.id, t.name, t.type, t.serialization_format, "
                       "(SELECT COUNT(*) FROM messages m WHERE m.topic_id = t.id) FROM topics t ORDER BY t.id",
                       s);
      !r) {
    return r.error();
  }
  std::vector<Rosbag2Topic> out;
  int rc = 0;
  while ((rc = sqlite3_step(s.stmt)) == SQLITE_ROW) {
    Rosbag2Topic t;
    t.id = sqlite3_column_int64(s.stmt, 0);
    t.name = column_text(s.stmt, 1);
    t.type = column_text(s.stmt, 2);
    t.serialization_format = column_text(s.stmt, 3);
    t.message_count = static_cast<std::uint64_t>(sqlite3_column_int64(s.stmt, 4));
    out.push_back(std::move(t));
  }
  if (rc != SQLITE_DONE) return Error{fmt::format("rosbag2: reading topics of {}: {}", file.string(), sqlite3_errmsg(d.db))};
  return out;
}

}  // namespace

Rosbag2Reader::~Rosbag2Reader() = default;

Result<std::unique_ptr<Rosbag2Reader>> Rosbag2Reader::open(const std::filesystem::path& path) {
  std::unique_ptr<Rosbag2Reader> reader(new Rosbag2Reader());
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
      if (entry.is_regular_file() && entry.path().extension() == ".db3") reader->files_.push_back(entry.path());
    }
    std::sort(reader->files_.begin(), reader->files_.end());
    if (reader->files_.empty()) return Error{fmt::format("rosbag2: no .db3 file in {}", path.string())};
  } else if (std::filesystem::is_regular_file(path, ec)) {
    reader->files_.push_back(path);
  } else {
    return Error{fmt::format("rosbag2: {} is neither a bag directory nor a .db3 file", path.string())};
  }
  for (const auto& file : reader->files_) {
    Database d;
    if (auto r = open_database(file, d); !r) return r.error();
    auto topics = file_topics(d, file);
    if (!topics) return topics.error();
    for (Rosbag2Topic& t : *topics) {
      auto it = std::find_if(reader->topics_.begin(), reader->topics_.end(),
                             [&](const Rosbag2Topic& e) { return e.name == t.name; });
      if (it == reader->topics_.end()) {
        t.id = static_cast<std::int64_t>(reader->topics_.size());
        reader->topics_.push_back(std::move(t));
      } else {
        it->message_count += t.message_count;
      }
    }
  }
  return reader;
}

Result<void> Rosbag2Reader::for_each(const std::function<void(const Rosbag2Message&)>& on_message,
                                     const std::vector<std::string>& topic_names) {
  for (const auto& file : files_) {
    Database d;
    if (auto r = open_database(file, d); !r) return r;
    auto topics = file_topics(d, file);
    if (!topics) return topics.error();
    std::map<std::int64_t, const Rosbag2Topic*> by_file_id;
    for (const Rosbag2Topic& t : *topics) {
      if (!topic_names.empty() && std::find(topic_names.begin(), topic_names.end(), t.name) == topic_names.end()) {
        continue;
      }
      for (const Rosbag2Topic& merged : topics_) {
        if (merged.name == t.name) by_file_id[t.id] = &merged;
      }
    }
    Statement s;
    if (auto r = prepare(d, file, "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id", s); !r) {
      return r;
    }
    int rc = 0;
    while ((rc = sqlite3_step(s.stmt)) == SQLITE_ROW) {
      const auto it = by_file_id.find(sqlite3_column_int64(s.stmt, 0));
      if (it == by_file_id.end()) continue;
      const auto* blob = static_cast<const std::byte*>(sqlite3_column_blob(s.stmt, 2));
      const int bytes = sqlite3_column_bytes(s.stmt, 2);
      Rosbag2Message m;
      m.topic = it->second;
      m.log_time = Time::from_ns(sqlite3_column_int64(s.stmt, 1));
      m.data = std::span<const std::byte>(blob, blob == nullptr ? 0 : static_cast<std::size_t>(bytes));
      on_message(m);
    }
    if (rc != SQLITE_DONE) {
      return Error{fmt::format("rosbag2: reading messages of {}: {}", file.string(), sqlite3_errmsg(d.db))};
    }
  }
  return {};
}

}  // namespace cairn::drivers
