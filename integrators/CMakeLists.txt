# varp::integrators: concepts, the fixed-step and adaptive drivers, the step controller, the
# Lie-group steppers (header-only, steppers/), the SUNDIALS-backed schemes (compiled: src/) and
# the scheme registry.
file(GLOB VARP_INTEGRATORS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(varp_integrators STATIC ${VARP_INTEGRATORS_SOURCES})
add_library(varp::integrators ALIAS varp_integrators)
set_target_properties(varp_integrators PROPERTIES EXPORT_NAME integrators)
target_include_directories(varp_integrators PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(varp_integrators PUBLIC cxx_std_20)
target_link_libraries(varp_integrators PUBLIC varp::model SUNDIALS::cvode_shared SUNDIALS::arkode_shared
                      SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
                      SUNDIALS::sunlinsoldense_shared
                      PRIVATE $<BUILD_INTERFACE:varp_warnings>)
# One translation unit: both parse the steppers and the SUNDIALS wrapper (scheme_info.cpp derives
# the table from the scheme types).
varp_unity_group(varp_integrators integrators src/scheme_info.cpp src/sundials.cpp)
