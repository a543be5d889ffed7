#include "sphswe/couple/outgoing_history.hpp"

#include <algorithm>
#include <cmath>

namespace sphswe::couple {

void OutgoingHistory::record(real time, const boundary::State& own) {
  while (!records_.empty() && records_.back().time >= time) records_.pop_back();  // kept in time order
  records_.push_back({time, own});
  // Keep one record older than the horizon, so that `at` interpolates right up to it.
  while (records_.size() > 2 && records_[1].time < time - seconds) records_.pop_front();
}

boundary::State OutgoingHistory::at(real time) const noexcept {
  if (records_.empty()) return {};
  if (time <= records_.front().time) return records_.front().state;
  if (time >= records_.back().time) return records_.back().state;
  const auto after = std::lower_bound(records_.begin(), records_.end(), time,
                                      [](const Record& r, real t) { return r.time < t; });
  const Record &b = *after, &a = *(after - 1);
  const real w = (time - a.time) / (b.time - a.time);
  return {a.state.depth + w * (b.state.depth - a.state.depth),
          a.state.normal_velocity + w * (b.state.normal_velocity - a.state.normal_velocity)};
}

boundary::State OutgoingHistory::reached(real distance, real g) const noexcept {
  if (records_.empty()) return {};
  const Record& newest = records_.back();
  const real speed = newest.state.normal_velocity + std::sqrt(g * std::max(newest.state.depth, real(0)));
  if (!(distance > 0) || !(speed > 0)) return newest.state;
  return at(newest.time - distance / speed);
}

}  // namespace sphswe::couple
