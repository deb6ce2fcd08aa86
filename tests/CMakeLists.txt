include(GoogleTest)

# Every test carries one ctest label:
#   unit   the library, integrators, parser and study engine, called in-process;
#   cli    drives the built `varp` command (includes run_varp.hpp or uses VARP_EXE);
#   heavy  end-to-end suites (VARP_HEAVY_TESTS): the golden catalog, the report, and the study
#          suites that run whole studies through the command. The release suite runs them;
#          `ctest --preset debug` (scripts/sanitize.sh) leaves them out, as 10-30 times slower
#          under the sanitizers they would not fit CI's time. The sanitizers still see the studies'
#          code through the in-process tests and cli_test.
# One label only: gtest_discover_tests cannot pass a list-valued property. The rule is inclusive:
# a new *_test.cpp is unit or cli by its source, and runs under the sanitizers unless it is added
# to VARP_HEAVY_TESTS.
set(VARP_HEAVY_TESTS reproduce_report_test golden_test converge_test stability_test montecarlo_test
    sweep_test compare_test optimize_test optimize_objective_test)

# Per test case; sanitized code runs 10-30 times slower than Release.
set(VARP_TEST_TIMEOUT 600)
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  set(VARP_TEST_TIMEOUT 1800)
endif()

# varp_add_test(<name> <source>...): a GoogleTest executable registered with ctest, one ctest
# entry per test case, labelled as above. Tests that drive the `varp` command find it through
# VARP_EXE.
function(varp_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE varp::studies GTest::gtest GTest::gtest_main varp_warnings)
  target_compile_definitions(${name} PRIVATE VARP_EXE="$<TARGET_FILE:varp>"
                             VARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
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
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT ${VARP_TEST_TIMEOUT} LABELS "${layer}")
endfunction()

# One test executable per *_test.cpp, named after the file.
file(GLOB VARP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${VARP_TEST_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  varp_add_test(${stem} ${src})
endforeach()
