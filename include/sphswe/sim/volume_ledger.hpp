#pragma once
// The volume ledger (README, "Outputs"): per output interval, water stored in 1D and 2D,
// cumulative inflow and outflow through open boundaries, cumulative 1D<-2D and 2D<-1D
// interface exchange, and the closure error
//   closure = [V(t) - V(0)] - [inflow - outflow] - [exchange_1d + exchange_2d],
// reported relative to max(V(0), inflow). The two exchange columns must cancel (what one
// model gives the other receives), so their sum is reported too.
#include <filesystem>
#include <fstream>
#include <vector>

#include "sphswe/sim/model.hpp"

namespace sphswe::sim {

struct LedgerRow {
  real time = 0;
  real volume_1d = 0, volume_2d = 0;
  real inflow = 0, outflow = 0;
  real exchange_1d = 0, exchange_2d = 0;
  real closure = 0;           ///< absolute (m^3)
  real relative_closure = 0;  ///< closure / reference volume
};

class VolumeLedger {
 public:
  /// `model_keys` ("1d" / "2d") tell which column each model's totals go to.
  void record(real time, const std::vector<const Model*>& models);
  const std::vector<LedgerRow>& rows() const noexcept { return rows_; }
  /// Largest |relative closure| over the run so far.
  real worst_relative_closure() const noexcept;
  void write_csv(const std::filesystem::path& file) const;

 private:
  std::vector<LedgerRow> rows_;
};

}  // namespace sphswe::sim
