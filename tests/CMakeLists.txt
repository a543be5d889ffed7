# One doctest executable per unit under test: tests/<area>/test_<unit>.cpp -> test_<unit>,
# registered in CTest under <area>/<unit>. Test data lives in tests/data/.
file(GLOB_RECURSE SPHSWE_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp")
add_library(sphswe_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(sphswe_doctest_main PUBLIC doctest::doctest)
foreach(source IN LISTS SPHSWE_TEST_SOURCES)
  get_filename_component(unit "${source}" NAME_WE)
  get_filename_component(area_dir "${source}" DIRECTORY)
  get_filename_component(area "${area_dir}" NAME)
  add_executable(${unit} "${source}" $<TARGET_OBJECTS:sphswe_doctest_main>)
  target_link_libraries(${unit} PRIVATE sphswe_engine doctest::doctest)
  target_include_directories(${unit} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(${unit} PRIVATE
    SPHSWE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    SPHSWE_CLI_PATH="$<TARGET_FILE:sphswe>"
    SPHSWE_CASES_DIR="${PROJECT_SOURCE_DIR}/cases")
  add_test(NAME ${area}/${unit} COMMAND ${unit})
  # Validation runs (test_*_validation) carry the label "validation": the sanitizer preset
  # skips them (they take minutes under ASan; the release preset runs them in seconds).
  set(labels ${area})
  if(unit MATCHES "_validation$")
    list(APPEND labels validation)
  endif()
  set_tests_properties(${area}/${unit} PROPERTIES TIMEOUT 600 LABELS "${labels}")
endforeach()
