include(GoogleTest)

# Every test carries one ctest label:
#   unit   the library, integrators, parser, study engine and the studies' C++ API, in-process;
#   cli    drives the built `varp` command (includes run_varp.hpp or uses VARP_EXE);
#   heavy  end-to-end suites (VARP_HEAVY_TESTS): the golden catalog, the report, the package, and
#          the study suites that run whole studies through the command. The release suite runs
#          them; `ctest --preset debug` (scripts/sanitize.sh) leaves them out: 10-30 times slower
#          under the sanitizers, they would not fit CI's time. The sanitizers still see the
#          studies' code through tests/studies/ (in-process) and cli_test.
# One label per gtest executable: gtest_discover_tests cannot pass a list-valued property. The
# rule is inclusive: a new *_test.cpp is unit or cli by its source, and runs under the sanitizers
# unless it is added to VARP_HEAVY_TESTS.
set(VARP_HEAVY_TESTS reproduce_report_test golden_test converge_test stability_test montecarlo_test
    sweep_test compare_test optimize_test optimize_objective_test)

# Per test case; sanitized code runs 10-30 times slower than Release.
set(VARP_TEST_TIMEOUT 600)
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  set(VARP_TEST_TIMEOUT 1800)
endif()

# What every test executable compiles and links with; tests that drive the `varp` command find it
# through VARP_EXE. The fixtures (support/: run_varp.hpp, golden_compare.hpp) are found from any
# subfolder of tests/.
function(varp_test_usage name)
  target_link_libraries(${name} PRIVATE varp_cli GTest::gtest GTest::gtest_main varp_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE VARP_EXE="$<TARGET_FILE:varp>"
                             VARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# One precompiled header for every test executable (gtest, <regex>, the standard library, Eigen):
# built once in this object library with the tests' flags, reused by each test (REUSE_FROM).
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_pch_anchor.cpp CONTENT "// the source of varp_test_pch\n")
add_library(varp_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch_anchor.cpp)
varp_test_usage(varp_test_pch)
varp_precompile(varp_test_pch <gtest/gtest.h> <regex>)

# varp_add_test(<name> <source>...): a GoogleTest executable registered with ctest, one ctest
# entry per test case, labelled as above. The test cases are listed when ctest runs (PRE_TEST),
# not after every link, so that a rebuild that relinks every test does not also run each of them.
function(varp_add_test name)
  add_executable(${name} ${ARGN})
  varp_test_usage(${name})
  varp_precompile_like(${name} varp_test_pch)
  add_dependencies(${name} varp)
  set(layer unit)
  foreach(src ${ARGN})
    file(READ ${src} text)
    if(text MATCHES "run_varp\\.hpp|VARP_EXE")
      set(layer cli)
    endif()
  endforeach()
  if(name IN_LIST VARP_HEAVY_TESTS)
    set(layer heavy)
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT ${VARP_TEST_TIMEOUT} LABELS "${layer}")
endfunction()

# One test executable per *_test.cpp, named after the file, wherever it sits under tests/ (the
# folders mirror the layers of the code; names stay unique: two files of one name are an error).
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
                     LABELS "heavy" TIMEOUT 1200)
