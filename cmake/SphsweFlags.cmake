# Compiler flags shared by the engine, tests and benchmarks: one interface target.
add_library(sphswe_flags INTERFACE)
# GCC 12 warns inside its own AVX-512 intrinsics (_mm512_undefined_pd; GCC PR 105593, fixed in 13).
target_compile_options(sphswe_flags INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized -Wno-uninitialized>)
if(SPHSWE_NATIVE)
  target_compile_options(sphswe_flags INTERFACE -march=native)
endif()
if(SPHSWE_DEBUG_CHECKS)
  target_compile_definitions(sphswe_flags INTERFACE SPHSWE_DEBUG_CHECKS=1)
endif()
if(SPHSWE_PGO STREQUAL "generate")
  target_compile_options(sphswe_flags INTERFACE -fprofile-generate -fprofile-update=atomic "-fprofile-dir=${SPHSWE_PGO_DIR}")
  target_link_options(sphswe_flags INTERFACE -fprofile-generate -fprofile-update=atomic)
elseif(SPHSWE_PGO STREQUAL "use")
  # Stale profiles (sources edited after training) only warn; GCC makes the mismatch an error.
  target_compile_options(sphswe_flags INTERFACE -fprofile-use -fprofile-correction -Wno-missing-profile
    -Wno-error=coverage-mismatch "-fprofile-dir=${SPHSWE_PGO_DIR}")
  target_link_options(sphswe_flags INTERFACE -fprofile-use)
elseif(NOT SPHSWE_PGO STREQUAL "")
  message(FATAL_ERROR "SPHSWE_PGO must be '', 'generate' or 'use', not '${SPHSWE_PGO}'")
endif()
