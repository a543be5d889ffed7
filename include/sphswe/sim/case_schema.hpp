#pragma once
// The engine's case-file schema: every table and key a case may use, with types, units,
// defaults and bounds. cases/README.md's key reference is generated from it
// (`sphswe schema`), and a test checks the two agree.
#include "sphswe/io/case_schema.hpp"

namespace sphswe::sim {

const io::TableSpec& case_schema();

}  // namespace sphswe::sim
