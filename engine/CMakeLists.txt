# The engine library: every .cpp under engine/ except the CLI's main.
file(GLOB_RECURSE SPHSWE_ENGINE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(FILTER SPHSWE_ENGINE_SOURCES EXCLUDE REGEX "/app/")
add_library(sphswe_engine STATIC ${SPHSWE_ENGINE_SOURCES})
target_include_directories(sphswe_engine PUBLIC "${PROJECT_SOURCE_DIR}/include" ${HDF5_INCLUDE_DIRS})
target_link_libraries(sphswe_engine PUBLIC sphswe_flags xsimd TBB::tbb toml11::toml11 ${HDF5_C_LIBRARIES} Threads::Threads)
target_compile_definitions(sphswe_engine PUBLIC ${HDF5_DEFINITIONS}
  SPHSWE_VERSION="${PROJECT_VERSION}" SPHSWE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The CLI lands at build/sphswe (README).
add_executable(sphswe app/main.cpp)
target_link_libraries(sphswe PRIVATE sphswe_engine)
set_target_properties(sphswe PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
