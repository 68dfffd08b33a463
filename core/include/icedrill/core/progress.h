// A progress line on stderr for long work (simulated time, rate, ETA). Shown only when
// stderr is a terminal unless forced, and throttled so that it costs nothing in hot loops.
#pragma once

#include <chrono>
#include <string>

namespace icedrill::core {

class Progress {
 public:
  // total: the amount of work (steps, runs, seconds); unit: its name for the display.
  Progress(std::string label, double total, std::string unit = "",
           bool enabled = stderr_is_terminal());
  ~Progress();
  // Reports that `done` of `total` is finished; redraws at most ~5 times a second.
  void update(double done, const std::string& extra = "");
  // Draws the final state and ends the line.
  void finish(const std::string& extra = "");
  double elapsed_seconds() const;
  bool enabled() const { return enabled_; }

  static bool stderr_is_terminal();

 private:
  std::string label_;
  double total_;
  std::string unit_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  void draw(double done, const std::string& extra);
};

// "1h 02m", "3m 05s", "12.3 s".
std::string format_duration(double seconds);

}  // namespace icedrill::core
