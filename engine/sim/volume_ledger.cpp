#include "sphswe/sim/volume_ledger.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sphswe::sim {

void VolumeLedger::record(real time, const std::vector<const Model*>& models) {
  LedgerRow row;
  row.time = time;
  for (const Model* model : models) {
    const BoundaryTotals totals = model->boundary_totals();
    const real volume = model->stored_volume();
    if (model->key() == "1d") {
      row.volume_1d += volume;
      row.exchange_1d += totals.exchange;
    } else {
      row.volume_2d += volume;
      row.exchange_2d += totals.exchange;
    }
    row.inflow += totals.inflow;
    row.outflow += totals.outflow;
  }
  const LedgerRow& first = rows_.empty() ? row : rows_.front();
  const real initial = first.volume_1d + first.volume_2d;
  row.closure = (row.volume_1d + row.volume_2d - initial) - (row.inflow - row.outflow) -
                (row.exchange_1d + row.exchange_2d);
  const real reference = std::max({initial, row.inflow, real(1e-300)});
  row.relative_closure = row.closure / reference;
  rows_.push_back(row);
}

real VolumeLedger::worst_relative_closure() const noexcept {
  real worst = 0;
  for (const LedgerRow& row : rows_) worst = std::max(worst, std::abs(row.relative_closure));
  return worst;
}

void VolumeLedger::write_csv(const std::filesystem::path& file) const {
  std::FILE* out = std::fopen(file.c_str(), "w");
  if (!out) throw std::runtime_error("cannot write " + file.string());
  std::fprintf(out,
               "time [s],volume_1d [m^3],volume_2d [m^3],inflow [m^3],outflow [m^3],exchange_1d [m^3],"
               "exchange_2d [m^3],exchange_sum [m^3],closure [m^3],relative_closure [1]\n");
  for (const LedgerRow& r : rows_)
    std::fprintf(out, "%.9g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.6e,%.6e,%.6e\n", r.time, r.volume_1d, r.volume_2d,
                 r.inflow, r.outflow, r.exchange_1d, r.exchange_2d, r.exchange_1d + r.exchange_2d, r.closure,
                 r.relative_closure);
  std::fclose(out);
}

}  // namespace sphswe::sim
