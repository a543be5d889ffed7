#pragma once
// The list of a particle set's fields: name, units, description and access class.
// The store allocates and permutes from it; the HDF5 and XDMF writers name datasets from it.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sphswe/simd/batch.hpp"

namespace sphswe {

/// Hot fields are read by neighbour loops and live together in one arena; cold fields
/// (previous-step values, diagnostics) live in another, so the pair loops' cache lines
/// carry only what they use.
enum class FieldAccess : std::uint8_t { hot, cold };

struct FieldInfo {
  std::string name;         ///< dataset name in result.h5 ("x", "d", "Q", ...)
  std::string units;        ///< SI units ("m", "m/s", "m^2", "1")
  std::string description;  ///< one line for the HDF5 attribute and the README
  FieldAccess access = FieldAccess::cold;
  real padding_value = 0;   ///< value of padding lanes and of newly added particles
  bool output = true;       ///< written to result.h5 / result.xdmf
  /// Kept across a reordering. False for scratch that every pass reading it rewrites after the
  /// neighbour update's sort (a step's start-of-step copies, one pass's sums for the next):
  /// the store does not permute it, so after a reorder it holds stale values (NaN in builds
  /// with SPHSWE_DEBUG_CHECKS, so that a read before the rewrite shows).
  bool carried = true;
};

using FieldId = std::uint32_t;

class FieldRegistry {
 public:
  /// Adds a field; names are unique within a registry.
  FieldId add(FieldInfo info);
  std::size_t size() const noexcept { return fields_.size(); }
  const FieldInfo& info(FieldId id) const { return fields_.at(id); }
  std::optional<FieldId> find(std::string_view name) const;
  /// Like find, but throws std::logic_error naming the missing field.
  FieldId require(std::string_view name) const;
  const std::vector<FieldInfo>& fields() const noexcept { return fields_; }

 private:
  std::vector<FieldInfo> fields_;
};

}  // namespace sphswe
