#include "experiments/sweep/progress.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

namespace sightline {

Progress::Progress(std::size_t total, bool enabled, std::string label, std::string unit, bool terminal_only)
    : total_(total), tty_(::isatty(STDERR_FILENO)), label_(std::move(label)), unit_(std::move(unit)),
      start_(Clock::now()), last_(start_) {
  enabled_ = enabled && total > 0 && (tty_ || !terminal_only);
}

void Progress::done_one() {
  const std::size_t done = ++done_;
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = Clock::now();
  // A terminal is redrawn at most ten times a second; a log gets a line every five seconds.
  const auto every = tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(5000);
  if (done != total_ && now - last_ < every) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = elapsed / done * (total_ - done);
  char line[200];
  if (tty_) {
    const int width = 30, filled = static_cast<int>(width * done / total_);
    std::snprintf(line, sizeof line, "\r[%-*s] %zu/%zu %s, %.0f s elapsed, ETA %.0f s ", width,
                  std::string(filled, '#').c_str(), done, total_, unit_.c_str(), elapsed, eta);
    std::cerr << line << (done == total_ ? "\n" : "") << std::flush;
  } else {
    std::snprintf(line, sizeof line, "%s: %zu/%zu %s, %.0f s elapsed, ETA %.0f s", label_.c_str(), done, total_,
                  unit_.c_str(), elapsed, eta);
    std::cerr << line << "\n";
  }
}

}  // namespace sightline
