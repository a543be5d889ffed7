#pragma once
// Run progress on stderr: simulated time / end time, steps, rates and ETA.
//
// Terminal mode (stderr is a tty): one bar line redrawn in place with '\r', at most every
// redraw interval (default 0.1 s):
//   [##########..........]  50.0%  t 10.0/20 s  4123 steps  812 steps/s  1.97 sim s/s  ETA 5s
// Plain mode (log file, pipe): one line every line interval (default 5 s):
//   progress: t = 10.0 / 20 s (50.0%), 4123 steps, 812 steps/s, 1.97 sim s/s, ETA 5s
// finish() prints a final line in both modes. Quiet prints nothing at all.
//
// Rates are averages since the first update() call, which also sets the starting point.
// update() reads steady_clock once and returns unless output is due, so calling it every
// step is cheap.
#include <chrono>
#include <cstdint>
#include <iostream>
#include <string>

namespace sphswe {

/// True when file descriptor 2 is a terminal.
bool stderr_is_terminal() noexcept;

class ProgressReporter {
 public:
  using clock = std::chrono::steady_clock;

  /// `terminal_mode` picks the bar (true) or plain lines (false); the default looks at fd 2,
  /// so pass it explicitly when `err` is not std::cerr.
  ProgressReporter(double t_end, bool quiet, std::ostream& err = std::cerr,
                   bool terminal_mode = stderr_is_terminal());
  /// Ends an unfinished bar line, so whatever is printed next starts on a fresh line.
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  /// Interval between plain lines (default 5 s); 0 prints on every update.
  void set_line_interval(clock::duration interval) noexcept { line_interval_ = interval; }
  /// Interval between bar redraws in terminal mode (default 100 ms).
  void set_redraw_interval(clock::duration interval) noexcept { redraw_interval_ = interval; }

  void update(double sim_time, std::int64_t steps);
  /// Prints the final state (once); later update() calls print nothing.
  void finish(double sim_time, std::int64_t steps);
  /// Ends the bar line (terminal mode) so a warning can be printed; the next update redraws.
  void break_line();

  bool quiet() const noexcept { return quiet_; }
  bool terminal_mode() const noexcept { return terminal_; }

 private:
  struct Rates {
    double fraction = 0;           ///< sim_time / t_end, clamped to [0, 1]
    double steps_per_second = -1;  ///< < 0: not known yet
    double sim_per_wall = -1;
    double eta_seconds = -1;
    double wall_seconds = 0;
  };
  Rates rates(double sim_time, std::int64_t steps, clock::time_point now) const;
  void draw(double sim_time, std::int64_t steps, clock::time_point now, bool final);

  double t_end_;
  bool quiet_;
  std::ostream& err_;
  bool terminal_;
  clock::duration line_interval_ = std::chrono::seconds(5);
  clock::duration redraw_interval_ = std::chrono::milliseconds(100);

  bool started_ = false, finished_ = false, bar_open_ = false;
  clock::time_point start_wall_{}, next_output_{};
  double start_sim_ = 0;
  std::int64_t start_steps_ = 0;
  std::size_t last_bar_length_ = 0;
};

/// "1h02m", "3m05s", "12s", or "--" for a negative (unknown) duration.
std::string format_duration(double seconds);

}  // namespace sphswe
