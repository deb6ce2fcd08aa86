# varp::studies: the study engine (engine/: threads, MPI, resume, run records, output
# directories) and each study as a library function (one folder per study). The `varp` command
# (cli/) is the only place that parses command lines.
file(GLOB VARP_STUDIES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/converge/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/stability/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/montecarlo/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sweep/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/compare/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/optimize/*.cpp)
add_library(varp_studies STATIC ${VARP_STUDIES_SOURCES})
add_library(varp::studies ALIAS varp_studies)
set_target_properties(varp_studies PROPERTIES EXPORT_NAME studies)
varp_header_folder(studies ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(varp_studies PUBLIC varp::sim NLopt::nlopt Threads::Threads
                      PRIVATE $<BUILD_INTERFACE:varp_warnings>)
varp_precompile(varp_studies)
varp_unity_group(varp_studies engine engine/context.cpp engine/output_dir.cpp engine/parallel.cpp
                 engine/run_record.cpp)
varp_unity_group(varp_studies converge converge/converge_orders.cpp converge/converge_run.cpp
                 converge/converge_write.cpp)
# The studies of sets of flights (montecarlo, sweep, compare) share one translation unit: each is
# small, and alone each would pay again for the headers they share (~4 CPU-s).
varp_unity_group(varp_studies flight_sets montecarlo/montecarlo_run.cpp montecarlo/montecarlo_write.cpp
                 montecarlo/montecarlo_levels.cpp
                 sweep/sweep_design.cpp sweep/sweep_run.cpp sweep/sweep_write.cpp
                 compare/compare_row.cpp compare/compare_run.cpp compare/compare_write.cpp)
varp_unity_group(varp_studies stability stability/stability_dt.cpp stability/stability_grids.cpp
                 stability/stability_hover.cpp stability/stability_options.cpp
                 stability/stability_rows.cpp stability/stability_run.cpp stability/stability_write.cpp
                 stability/settling_floor.cpp stability/stability_floor.cpp stability/step_map.cpp
                 stability/stability_traps.cpp)
varp_unity_group(varp_studies optimize optimize/objective.cpp optimize/optimize_run.cpp
                 optimize/mismatch.cpp optimize/optimize_write.cpp optimize/phase.cpp optimize/scenario_set.cpp
                 optimize/search.cpp optimize/sensitivity.cpp optimize/validation.cpp
                 optimize/variables.cpp)
if(MPI_CXX_FOUND)
  target_link_libraries(varp_studies PUBLIC MPI::MPI_CXX)
  target_compile_definitions(varp_studies PUBLIC VARP_HAVE_MPI=1)
endif()

# The command line: one file per command, the option parser they share (command.cpp), the
# options common to the studies (study_options.cpp) and the runner of the figure scripts
# (figure_scripts.cpp). The only code that uses Boost.Program_options;
# not installed (the tests of the command line link it).
file(GLOB VARP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/cmd_*.cpp)
list(APPEND VARP_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/command.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/study_options.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/cli/figure_scripts.cpp)
add_library(varp_cli STATIC ${VARP_CLI_SOURCES})
target_include_directories(varp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(varp_cli PUBLIC varp::studies Boost::program_options PRIVATE varp_warnings)
target_compile_definitions(varp_cli PRIVATE VARP_PLOTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plots")
# One translation unit for the commands, without a precompiled header: built once, a PCH of
# Boost.Program_options costs more than it saves for one unit and main.cpp (measured).
varp_unity_group(varp_cli cli ${VARP_CLI_SOURCES})

add_executable(varp cli/main.cpp)
target_link_libraries(varp PRIVATE varp_cli varp_warnings)
set_target_properties(varp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
