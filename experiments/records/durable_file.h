// Writes that survive a crash: a whole file replaced atomically (tables, run files) and a
// locked append-only log whose every line is on disk before append returns (runs.jsonl).
// Both fsync the directory entry as well as the data.
#pragma once

#include <filesystem>
#include <mutex>
#include <string>

namespace sightline {

/// Writes `content` to `path` atomically: a temporary file in the same folder, flushed and
/// fsynced, then renamed over `path`. Throws InputError naming the path when it cannot.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Appends lines to a file; each append is flushed and fsynced before it returns, so a killed
/// writer loses at most the line in flight. Holds an exclusive lock on the file: a second sweep
/// on the same runs file (run twice, or a requeued Slurm task whose first instance still runs)
/// would record every run twice, so it is an InputError.
class DurableAppender {
 public:
  explicit DurableAppender(const std::filesystem::path& path);
  ~DurableAppender();
  DurableAppender(const DurableAppender&) = delete;
  DurableAppender& operator=(const DurableAppender&) = delete;
  /// Appends `line` and a newline; thread-safe. Throws IoError when the write fails.
  void append(const std::string& line);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::mutex mutex_;
};

}  // namespace sightline
