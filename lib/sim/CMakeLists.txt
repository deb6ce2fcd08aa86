# varp::sim: the configuration of a flight (parameter registry, INI, scenario catalog), the law
# and plant registries, the system of a configuration, run_flight with its metrics, and the files
# of one flight. No command-line parsing: studies and user code call it directly.
file(GLOB VARP_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(varp_sim STATIC ${VARP_SIM_SOURCES})
add_library(varp::sim ALIAS varp_sim)
set_target_properties(varp_sim PROPERTIES EXPORT_NAME sim)
varp_header_folder(sim ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(varp_sim PUBLIC $<BUILD_INTERFACE:${VARP_BUILD_INCLUDE_DIR}>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(varp_sim PUBLIC varp::integrators PRIVATE $<BUILD_INTERFACE:varp_warnings>)
varp_precompile(varp_sim)
# law_<name>.cpp and linearize.cpp stay alone: each instantiates the schemes (the eigen solver) for
# its types, the heavy translation units that a build runs in parallel.
varp_unity_group(varp_sim sim_text catalog.cpp files.cpp ini.cpp json_writer.cpp number_text.cpp)
varp_unity_group(varp_sim sim_flight flight.cpp laws.cpp summary.cpp summary_json.cpp trajectory_csv.cpp)
