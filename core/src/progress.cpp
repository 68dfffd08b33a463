#include "icedrill/core/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace icedrill::core {

bool Progress::stderr_is_terminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

std::string format_duration(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%dm %02ds", static_cast<int>(s / 60),
                  static_cast<int>(std::fmod(s, 60)));
  } else {
    std::snprintf(buf, sizeof buf, "%dh %02dm", static_cast<int>(s / 3600),
                  static_cast<int>(std::fmod(s, 3600) / 60));
  }
  return buf;
}

Progress::Progress(std::string label, double total, std::string unit, bool enabled)
    : label_(std::move(label)), total_(total), unit_(std::move(unit)), enabled_(enabled) {
  start_ = std::chrono::steady_clock::now();
  last_draw_ = start_ - std::chrono::seconds(1);
}

Progress::~Progress() {
  if (enabled_ && !finished_) std::fputs("\n", stderr);
}

double Progress::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(double done, const std::string& extra) {
  if (!enabled_) return;
  auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  draw(done, extra);
}

void Progress::finish(const std::string& extra) {
  if (!enabled_ || finished_) return;
  draw(total_, extra);
  std::fputs("\n", stderr);
  finished_ = true;
}

void Progress::draw(double done, const std::string& extra) {
  const double frac = total_ > 0 ? std::min(1.0, std::max(0.0, done / total_)) : 1.0;
  const int width = 24;
  const int filled = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  const double t = elapsed_seconds();
  const double eta = frac > 0 ? t * (1 - frac) / frac : NAN;
  std::fprintf(stderr, "\r%s [%s] %5.1f%% %s%s elapsed %s ETA %s  ", label_.c_str(), bar.c_str(),
               100 * frac, extra.c_str(), extra.empty() ? "" : " ", format_duration(t).c_str(),
               format_duration(eta).c_str());
  std::fflush(stderr);
}

}  // namespace icedrill::core
