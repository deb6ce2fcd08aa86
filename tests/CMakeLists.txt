include(GoogleTest)

# varp_add_test(<name> <source>...): a GoogleTest executable registered with ctest, one ctest
# entry per test case. Tests that drive the `varp` command find it through VARP_EXE.
function(varp_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE varp_cli GTest::gtest GTest::gtest_main varp_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)  # fixtures
  target_compile_definitions(${name} PRIVATE VARP_EXE="$<TARGET_FILE:varp>"
                             VARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} varp)
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# One test executable per *_test.cpp, named after the file. The folders mirror the layers of the
# code (lie, model, control, loops, integrators, sim, engine, studies, cli) plus golden/.
file(GLOB_RECURSE VARP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${VARP_TEST_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  varp_add_test(${stem} ${src})
endforeach()

# The installable package: install this tree, build examples/custom_law against it, compare its
# numbers with varp's (tests/package/custom_law_test.sh). Builds a project: heavy.
add_test(NAME package.CustomLawExampleBuildsAgainstTheInstalledTreeAndMatchesVarp
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/custom_law_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.CustomLawExampleBuildsAgainstTheInstalledTreeAndMatchesVarp PROPERTIES
                     LABELS "package;heavy" TIMEOUT 1200)
