#include "sphswe/io/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sphswe {

bool stderr_is_terminal() noexcept { return ::isatty(STDERR_FILENO) == 1; }

std::string format_duration(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) return "--";
  const auto total = static_cast<long long>(std::llround(seconds));
  const long long h = total / 3600, m = total / 60 % 60, s = total % 60;
  char buffer[48];
  if (h > 0)
    std::snprintf(buffer, sizeof buffer, "%lldh%02lldm", h, m);
  else if (m > 0)
    std::snprintf(buffer, sizeof buffer, "%lldm%02llds", m, s);
  else
    std::snprintf(buffer, sizeof buffer, "%llds", s);
  return buffer;
}

namespace {

// Decimals for simulated times: about four significant digits of the end time.
int time_decimals(double t_end) {
  if (!(t_end > 0)) return 3;
  return std::clamp(3 - static_cast<int>(std::floor(std::log10(t_end))), 0, 6);
}

std::string format_rate(double value) {
  if (value < 0) return "--";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, value >= 100 ? "%.0f" : "%.3g", value);
  return buffer;
}

// Total run time: tenths of a second for short runs, where "0s" would say nothing.
std::string format_wall(double seconds) {
  if (!(seconds >= 0) || seconds >= 59.95) return format_duration(seconds);
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1fs", seconds);
  return buffer;
}

}  // namespace

ProgressReporter::ProgressReporter(double t_end, bool quiet, std::ostream& err, bool terminal_mode)
    : t_end_(t_end), quiet_(quiet), err_(err), terminal_(terminal_mode) {}

ProgressReporter::~ProgressReporter() {
  try {
    break_line();
  } catch (...) {  // a destructor must not throw; a lost newline is harmless
  }
}

void ProgressReporter::break_line() {
  if (!bar_open_) return;
  err_ << '\n' << std::flush;
  bar_open_ = false;
  last_bar_length_ = 0;
}

ProgressReporter::Rates ProgressReporter::rates(double sim_time, std::int64_t steps, clock::time_point now) const {
  Rates r;
  r.fraction = t_end_ > 0 ? std::clamp(sim_time / t_end_, 0.0, 1.0) : 1.0;
  r.wall_seconds = std::chrono::duration<double>(now - start_wall_).count();
  if (r.wall_seconds > 0 && steps > start_steps_) {
    r.steps_per_second = static_cast<double>(steps - start_steps_) / r.wall_seconds;
    r.sim_per_wall = (sim_time - start_sim_) / r.wall_seconds;
    if (r.sim_per_wall > 0) r.eta_seconds = std::max(0.0, t_end_ - sim_time) / r.sim_per_wall;
  }
  return r;
}

void ProgressReporter::update(double sim_time, std::int64_t steps) {
  if (quiet_ || finished_) return;
  const clock::time_point now = clock::now();
  if (!started_) {
    started_ = true;
    start_wall_ = now;
    start_sim_ = sim_time;
    start_steps_ = steps;
    // The bar appears at once; plain lines only after a full interval, unless it is zero.
    next_output_ = terminal_ ? now : now + line_interval_;
  }
  if (now < next_output_) return;
  draw(sim_time, steps, now, false);
  next_output_ = now + (terminal_ ? redraw_interval_ : line_interval_);
}

void ProgressReporter::finish(double sim_time, std::int64_t steps) {
  if (quiet_ || finished_) return;
  const clock::time_point now = clock::now();
  if (!started_) {
    started_ = true;
    start_wall_ = now;
  }
  draw(sim_time, steps, now, true);
  finished_ = true;
}

void ProgressReporter::draw(double sim_time, std::int64_t steps, clock::time_point now, bool final) {
  const Rates r = rates(sim_time, steps, now);
  const int decimals = time_decimals(t_end_);
  char buffer[320];
  if (terminal_) {
    constexpr int width = 20;
    const int filled = static_cast<int>(r.fraction * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(width - filled), '.');
    const std::string tail = final ? "done in " + format_wall(r.wall_seconds) : "ETA " + format_duration(r.eta_seconds);
    std::snprintf(buffer, sizeof buffer, "[%s] %5.1f%%  t %.*f/%g s  %lld steps  %s steps/s  %s sim s/s  %s",
                  bar.c_str(), 100 * r.fraction, decimals, sim_time, t_end_, static_cast<long long>(steps),
                  format_rate(r.steps_per_second).c_str(), format_rate(r.sim_per_wall).c_str(), tail.c_str());
    std::string line = buffer;
    const std::size_t length = line.size();
    // Blank out what is left of a longer previous line.
    if (length < last_bar_length_) line.append(last_bar_length_ - length, ' ');
    err_ << '\r' << line;
    last_bar_length_ = length;
    bar_open_ = true;
    if (final) break_line();
    err_ << std::flush;
    return;
  }
  if (final)
    std::snprintf(buffer, sizeof buffer,
                  "finished: t = %.*f / %g s, %lld steps in %s wall (%s steps/s, %s sim s/s)", decimals, sim_time,
                  t_end_, static_cast<long long>(steps), format_wall(r.wall_seconds).c_str(),
                  format_rate(r.steps_per_second).c_str(), format_rate(r.sim_per_wall).c_str());
  else
    std::snprintf(buffer, sizeof buffer, "progress: t = %.*f / %g s (%.1f%%), %lld steps, %s steps/s, %s sim s/s, ETA %s",
                  decimals, sim_time, t_end_, 100 * r.fraction, static_cast<long long>(steps),
                  format_rate(r.steps_per_second).c_str(), format_rate(r.sim_per_wall).c_str(),
                  format_duration(r.eta_seconds).c_str());
  err_ << buffer << '\n' << std::flush;
}

}  // namespace sphswe
