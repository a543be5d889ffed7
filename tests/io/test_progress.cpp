#include <doctest/doctest.h>

#include <chrono>
#include <sstream>
#include <string>
#include <thread>

#include "sphswe/io/progress.hpp"

using sphswe::ProgressReporter;
using namespace std::chrono_literals;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::size_t count_of(const std::string& text, char c) {
  std::size_t n = 0;
  for (char x : text) n += x == c;
  return n;
}

}  // namespace

TEST_CASE("quiet prints nothing at all") {
  std::ostringstream err;
  {
    ProgressReporter quiet(20.0, true, err, false);
    quiet.set_line_interval(0s);
    for (int k = 0; k < 100; ++k) quiet.update(0.2 * k, k);
    quiet.finish(20.0, 100);
    ProgressReporter quiet_bar(20.0, true, err, true);
    quiet_bar.update(1.0, 1);
    quiet_bar.finish(20.0, 2);
  }
  CHECK(err.str().empty());
}

TEST_CASE("plain mode prints lines with time, steps and ETA, then a final line") {
  std::ostringstream err;
  ProgressReporter progress(20.0, false, err, false);
  progress.set_line_interval(0s);
  progress.update(0.0, 0);
  std::this_thread::sleep_for(20ms);
  progress.update(10.0, 4123);
  progress.finish(20.0, 8000);
  progress.update(20.0, 8001);  // after finish: silent
  const std::string text = err.str();
  CHECK(count_of(text, '\n') == 3);
  CHECK(count_of(text, '\r') == 0);
  CHECK(contains(text, "t = 10.00 / 20 s (50.0%)"));
  CHECK(contains(text, "4123 steps"));
  CHECK(contains(text, "ETA "));
  CHECK(contains(text, "ETA --"));  // the first line has no rate yet
  CHECK(contains(text, "steps/s"));
  CHECK(contains(text, "finished: t = 20.00 / 20 s, 8000 steps"));
  CHECK_FALSE(contains(text, "8001"));
}

TEST_CASE("plain mode respects the line interval") {
  std::ostringstream err;
  ProgressReporter progress(1.0, false, err, false);
  progress.set_line_interval(1h);
  for (int k = 0; k < 1000; ++k) progress.update(0.001 * k, k);
  CHECK(err.str().empty());
  progress.finish(1.0, 1000);
  CHECK(count_of(err.str(), '\n') == 1);
  CHECK(contains(err.str(), "finished:"));
}

TEST_CASE("terminal mode redraws one line with carriage returns") {
  std::ostringstream err;
  {
    ProgressReporter progress(2.0, false, err, true);
    progress.set_redraw_interval(0s);
    progress.update(0.0, 0);
    std::this_thread::sleep_for(10ms);
    progress.update(1.0, 50);
    CHECK(count_of(err.str(), '\n') == 0);
    progress.break_line();  // e.g. before a warning
    CHECK(count_of(err.str(), '\n') == 1);
    progress.update(1.5, 75);
    progress.finish(2.0, 100);
  }
  const std::string text = err.str();
  CHECK(count_of(text, '\r') == 4);
  CHECK(count_of(text, '\n') == 2);  // the break and the end of the final bar; the destructor adds none
  CHECK(contains(text, "[##########..........]  50.0%"));
  CHECK(contains(text, "[####################] 100.0%"));
  CHECK(contains(text, "done in"));
  CHECK(contains(text, "ETA"));
}

TEST_CASE("an unfinished bar is ended by the destructor") {
  std::ostringstream err;
  {
    ProgressReporter progress(2.0, false, err, true);
    progress.update(0.5, 1);
  }
  CHECK(err.str().back() == '\n');
}

TEST_CASE("format_duration") {
  CHECK(sphswe::format_duration(-1) == "--");
  CHECK(sphswe::format_duration(12.4) == "12s");
  CHECK(sphswe::format_duration(185) == "3m05s");
  CHECK(sphswe::format_duration(3720) == "1h02m");
}
