// Progress on stderr for long commands (sweep: runs, run: control steps): a bar with elapsed
// time and ETA on a terminal, otherwise a line every few seconds. Thread-safe.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace sightline {

class Progress {
 public:
  /// `label` starts each non-terminal line ("sweep"); `unit` counts ("runs", "steps").
  /// `terminal_only`: print nothing unless stderr is a terminal.
  Progress(std::size_t total, bool enabled, std::string label, std::string unit, bool terminal_only = false);
  void done_one();

 private:
  using Clock = std::chrono::steady_clock;
  std::size_t total_;
  bool enabled_, tty_;
  std::string label_, unit_;
  std::atomic<std::size_t> done_{0};
  Clock::time_point start_, last_;
  std::mutex mutex_;
};

}  // namespace sightline
