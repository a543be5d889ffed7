#include "sphswe/core/field_registry.hpp"

#include <stdexcept>

namespace sphswe {

FieldId FieldRegistry::add(FieldInfo info) {
  if (info.name.empty()) throw std::logic_error("field registry: a field needs a name");
  if (find(info.name)) throw std::logic_error("field registry: field '" + info.name + "' registered twice");
  fields_.push_back(std::move(info));
  return static_cast<FieldId>(fields_.size() - 1);
}

std::optional<FieldId> FieldRegistry::find(std::string_view name) const {
  for (std::size_t k = 0; k < fields_.size(); ++k)
    if (fields_[k].name == name) return static_cast<FieldId>(k);
  return std::nullopt;
}

FieldId FieldRegistry::require(std::string_view name) const {
  if (auto id = find(name)) return *id;
  throw std::logic_error("field registry: no field named '" + std::string(name) + "'");
}

}  // namespace sphswe
