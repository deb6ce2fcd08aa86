include(GoogleTest)

# Every test carries one ctest label:
#   unit   the library, integrators, parser, study engine and the studies' C++ API, in-process;
#   cli    drives the built `varp` command (includes run_varp.hpp or uses VARP_EXE);
#   heavy  end-to-end suites (VARP_HEAVY_TESTS): the golden catalog, the report, the package, and
#          the study suites that run whole studies through the command. The release suite runs
#          them; `ctest --preset debug` (scripts/sanitize.sh) leaves them out: 10-30 times slower
#          under the sanitizers, they would not fit CI's time. The sanitizers still see the
#          studies' code through tests/studies/ (in-process) and cli_test.
# One label per test file (gtest_discover_tests cannot pass a list-valued property), by the file's
# name (stem). The rule is inclusive: a new *_test.cpp is unit or cli by its source, and runs under
# the sanitizers unless it is added to VARP_HEAVY_TESTS. output_faults_test is heavy for its kill
# tests, which rerun `reproduce --quick` six times (7 min under the sanitizers, 17 s in Release);
# obstacle_outputs_test for its three matplotlib runs (about 1 s each, like plot_test: 3 s in Release);
# help_test for its process per listed option of every command (35-48 s per command under the
# sanitizers, 6 min of CPU in all; under a second per command in Release): the parsing and
# checking of options stays under the sanitizers through param_fuzz_test and cli_test.
set(VARP_HEAVY_TESTS reproduce_report_test golden_test converge_test stability_test montecarlo_test optimize_summary_test
    sweep_test compare_test optimize_test optimize_objective_test plot_test output_faults_test
    obstacle_outputs_test help_test)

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

# The test cases of one file, registered with ctest under the file's name: `<stem>.<Suite>.<Case>`,
# labelled as above, whichever executable holds them. The file's suites are read from its
# TEST(/TEST_F(/TEST_P(/TYPED_TEST(/TYPED_TEST_P( lines and passed as the --gtest_filter of the
# discovery; gtest lists a value-parametrised case as `<Prefix>/<Suite>.<Case>/<n>` and a typed one
# as `<Suite>/<n>.<Case>`, hence a pattern per macro. The cases are listed when ctest runs
# (PRE_TEST), not after every link, so that a rebuild that relinks the tests does not run them.
function(varp_discover_file_tests exe src)
  get_filename_component(stem ${src} NAME_WE)
  file(READ ${src} text)
  set(layer unit)
  if(text MATCHES "run_varp\\.hpp|VARP_EXE")
    set(layer cli)
  endif()
  if(stem IN_LIST VARP_HEAVY_TESTS)
    set(layer heavy)
  endif()
  set(macro_re "^[ \t]*(TEST|TEST_F|TEST_P|TYPED_TEST|TYPED_TEST_P)\\([ \t]*([A-Za-z_][A-Za-z0-9_]*)")
  file(STRINGS ${src} lines REGEX "${macro_re}")
  set(suites)
  set(filter)
  foreach(line ${lines})
    if(NOT line MATCHES "${macro_re}")
      continue()  # the rest of a line that held a ';' (a one-line test body)
    endif()
    set(macro ${CMAKE_MATCH_1})
    set(suite ${CMAKE_MATCH_2})
    set(pattern_TEST "${suite}.*")
    set(pattern_TEST_F "${suite}.*")
    set(pattern_TEST_P "*/${suite}.*")
    set(pattern_TYPED_TEST "${suite}/*")
    set(pattern_TYPED_TEST_P "*/${suite}/*")
    if(NOT "${pattern_${macro}}" IN_LIST filter)
      list(APPEND filter "${pattern_${macro}}")
    endif()
    if(suite IN_LIST suites)
      continue()
    endif()
    list(APPEND suites ${suite})
    # One suite per file of an executable: otherwise the file's filter would claim the other
    # file's cases too, and they would run twice under two names.
    get_property(owner TARGET ${exe} PROPERTY VARP_SUITE_${suite})
    if(owner)
      message(FATAL_ERROR "test suite ${suite} is defined in two files of ${exe}: ${owner} and ${src}; "
                          "rename it in one of them")
    endif()
    set_property(TARGET ${exe} PROPERTY VARP_SUITE_${suite} ${src})
  endforeach()
  if(NOT filter)
    message(FATAL_ERROR "${src}: no TEST(, TEST_F(, TEST_P( or TYPED_TEST( line starts a test")
  endif()
  list(JOIN filter ":" filter)
  gtest_discover_tests(${exe} TEST_PREFIX "${stem}." TEST_FILTER "${filter}" TEST_LIST ${stem}_TESTS
                       DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT ${VARP_TEST_TIMEOUT} LABELS "${layer}")
endfunction()

# varp_add_tests(<exe> <source>...): one GoogleTest executable built from the sources of a folder.
# Each *_test.cpp used to be its own executable, and most of its compile time was the same gtest,
# Eigen, standard-library and varp inline code instantiated and optimised again in every file; a
# folder now compiles as unity translation units (CMake's UNITY_BUILD), so that code is compiled
# once per batch. VARP_TEST_UNITY_BATCH files make one translation unit (0: the whole folder).
# The sources of one folder must therefore not define the same name twice, even in an anonymous
# namespace: shared helpers live in support/, a file's own helpers are named after what they do.
# VARP_UNITY=OFF compiles every file alone.
function(varp_add_tests exe)
  add_executable(${exe} ${ARGN})
  varp_test_usage(${exe})
  if(exe IN_LIST VARP_TESTS_OF_COMPILED_CODE AND CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${exe} PRIVATE -O0)  # after the build type's -O3: the last one counts
  else()
    varp_precompile_like(${exe} varp_test_pch)
  endif()
  add_dependencies(${exe} varp)
  if(VARP_UNITY)
    set_target_properties(${exe} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${VARP_TEST_UNITY_BATCH})
  endif()
  foreach(src ${ARGN})
    varp_discover_file_tests(${exe} ${src})
  endforeach()
endfunction()
# 0, one translation unit per folder: measured with ccache off on a clean build of the tests,
# 264 CPU-s against 285 with batches of 4 (the 29 one-file executables took 393). Editing one test
# recompiles its whole folder: ~46 s for tests/sim or tests/cli, the largest. The shared PCH
# still pays with unity sources (275 CPU-s without it), and more so when one folder is rebuilt.
set(VARP_TEST_UNITY_BATCH 0)

# The executables whose code under test is compiled elsewhere (varp::sim, varp::studies and the
# `varp` binary, all -O3): in the release build their own code (set-up, assertions) is compiled
# without optimisation, which halves their compile time (the optimiser's work on gtest's and
# Eigen's inline code: measured on sim_tests, 22 CPU-s at -O0 against 41 at -O3; -O1 and -Og save
# little). Numbers are unchanged (no fast-math, no FMA in the portable build: IEEE results do not
# depend on the optimisation level); some cases run slower, because the linker keeps the test's
# unoptimised copy of an inline function the library shares (the fuzz test and the resume tests:
# the release suite takes ~10 s longer). model_tests and integrators_tests instantiate the
# header-only model and the steppers themselves: they are compiled as the library is, so that
# they test the code a flight runs. They reuse the shared PCH; the -O0 executables cannot (GCC
# refuses a PCH built with other optimisation flags) and parse the headers (~3 CPU-s each).
set(VARP_TESTS_OF_COMPILED_CODE sim_tests studies_tests cli_tests)

# One test executable per layer of the code, named after it; the folders of tests/ mirror the
# code's folders and map to the executables as follows (a new folder needs a row):
#   model_tests        lie/ model/ control/ loops/   varp::model, the header-only library
#   integrators_tests  integrators/                   varp::integrators
#   sim_tests          sim/                           varp::sim
#   studies_tests      engine/ studies/               varp::studies, through its C++ API
#   cli_tests          cli/ golden/                   the `varp` command
# The file names stay unique across folders: they name the ctest entries (two files of one name
# are an error).
set(VARP_TEST_EXE_lie model)
set(VARP_TEST_EXE_model model)
set(VARP_TEST_EXE_control model)
set(VARP_TEST_EXE_loops model)
set(VARP_TEST_EXE_integrators integrators)
set(VARP_TEST_EXE_sim sim)
set(VARP_TEST_EXE_engine studies)
set(VARP_TEST_EXE_studies studies)
set(VARP_TEST_EXE_cli cli)
set(VARP_TEST_EXE_golden cli)
file(GLOB_RECURSE VARP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(SORT VARP_TEST_SOURCES)
set(VARP_TEST_NAMES)
set(VARP_TEST_EXES)
foreach(src ${VARP_TEST_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  if(stem IN_LIST VARP_TEST_NAMES)
    message(FATAL_ERROR "two test files are named ${stem}.cpp under tests/: ${src}")
  endif()
  list(APPEND VARP_TEST_NAMES ${stem})
  get_filename_component(dir ${src} DIRECTORY)
  file(RELATIVE_PATH folder ${CMAKE_CURRENT_SOURCE_DIR} ${dir})
  set(exe "${VARP_TEST_EXE_${folder}}")
  if(NOT exe)
    message(FATAL_ERROR "${src}: tests/${folder}/ has no executable: add a VARP_TEST_EXE_ row in tests/CMakeLists.txt")
  endif()
  if(NOT exe IN_LIST VARP_TEST_EXES)
    list(APPEND VARP_TEST_EXES ${exe})
  endif()
  list(APPEND VARP_TEST_SOURCES_${exe} ${src})
endforeach()
foreach(exe ${VARP_TEST_EXES})
  varp_add_tests(${exe}_tests ${VARP_TEST_SOURCES_${exe}})
endforeach()

# The nine everyday tasks of a new user, through the command line (tests/cli/first_hour.sh): a few
# seconds, so it runs under the sanitizers too.
add_test(NAME first_hour.TheNineTasksOfANewUser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/first_hour.sh $<TARGET_FILE:varp>)
set_tests_properties(first_hour.TheNineTasksOfANewUser PROPERTIES LABELS "cli" TIMEOUT ${VARP_TEST_TIMEOUT})

# The installable package: install this tree, build examples/custom_law against it, compare its
# numbers with varp's (tests/package/custom_law_test.sh). Builds a project: heavy.
add_test(NAME package.CustomLawExampleBuildsAgainstTheInstalledTreeAndMatchesVarp
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/custom_law_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.CustomLawExampleBuildsAgainstTheInstalledTreeAndMatchesVarp PROPERTIES
                     LABELS "heavy" TIMEOUT 1200)
