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
# The built-in laws' files (law_<name>.cpp: each instantiates every scheme for its loops) form one
# translation unit: they share most of what they instantiate (the drivers, the SUNDIALS wrapper,
# the flight monitor, Eigen's fixed-size kernels), which costs a third less CPU than three units
# (measured: 43 s against 65 s). A user's law is its own file. linearize.cpp (the eigen solver)
# stays alone, so that it compiles in parallel with them.
varp_unity_group(varp_sim laws_builtin law_double_varp.cpp law_geometric_se3.cpp law_so3_varp_full.cpp)
varp_unity_group(varp_sim sim_text catalog.cpp files.cpp ini.cpp json_writer.cpp number_text.cpp)
varp_unity_group(varp_sim sim_flight flight.cpp laws.cpp summary.cpp summary_json.cpp trajectory_csv.cpp)
