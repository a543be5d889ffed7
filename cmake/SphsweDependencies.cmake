# Every dependency comes from a Debian package (see README, "Quick start").
# Debian's xsimd 8.1 config links a target `xtl`, so xtl must be found first.
find_package(xtl REQUIRED)
find_package(xsimd REQUIRED)
find_package(TBB REQUIRED COMPONENTS tbb)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(toml11 REQUIRED)
find_package(Threads REQUIRED)
if(SPHSWE_BUILD_TESTS)
  find_package(doctest REQUIRED)
endif()
if(SPHSWE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
