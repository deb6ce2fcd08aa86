include(GoogleTest)

# What every test executable compiles and links with; tests that drive the `varp` command find it
# through VARP_EXE. The helpers beside the tests (run_varp.hpp, golden_compare.hpp) are found from
# any subfolder of tests/.
function(varp_test_usage name)
  target_link_libraries(${name} PRIVATE varp_cli GTest::gtest GTest::gtest_main varp_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)  # fixtures
  target_compile_definitions(${name} PRIVATE VARP_EXE="$<TARGET_FILE:varp>"
                             VARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()

# One precompiled header for every test executable (gtest, <regex>, the standard library, Eigen):
# built once in this object library with the tests' flags, reused by each test (REUSE_FROM).
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_pch_anchor.cpp CONTENT "// the source of varp_test_pch\n")
add_library(varp_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch_anchor.cpp)
varp_test_usage(varp_test_pch)
varp_precompile(varp_test_pch <gtest/gtest.h> <regex>)

# varp_add_test(<name> <source>...): a GoogleTest executable registered with ctest, one ctest
# entry per test case. The test cases are listed when ctest runs (PRE_TEST), not after every link,
# so that a rebuild that relinks every test does not also run each of them.
function(varp_add_test name)
  add_executable(${name} ${ARGN})
  varp_test_usage(${name})
  varp_precompile_like(${name} varp_test_pch)
  add_dependencies(${name} varp)
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT 600)
endfunction()

# One test executable per *_test.cpp, named after the file, wherever it sits under tests/ (the
# names stay unique: two files of one name in different folders are an error).
file(GLOB_RECURSE VARP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(SORT VARP_TEST_SOURCES)
set(VARP_TEST_NAMES)
foreach(src ${VARP_TEST_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  if(stem IN_LIST VARP_TEST_NAMES)
    message(FATAL_ERROR "two test files are named ${stem}.cpp under tests/: ${src}")
  endif()
  list(APPEND VARP_TEST_NAMES ${stem})
  varp_add_test(${stem} ${src})
endforeach()

# The installable package: install this tree, build examples/custom_law against it, compare its
# numbers with varp's (tests/package/custom_law_test.sh). Builds a project: heavy.
add_test(NAME package.CustomLawExampleBuildsAgainstTheInstalledTreeAndMatchesVarp
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/custom_law_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.CustomLawExampleBuildsAgainstTheInstalledTreeAndMatchesVarp PROPERTIES
                     LABELS "package;heavy" TIMEOUT 1200)
