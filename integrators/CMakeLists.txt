# varp::integrators: state, stepper concepts, fixed-step Lie schemes and drivers (header-only),
# plus the SUNDIALS-backed schemes (compiled: src/*.cpp). A static library with PUBLIC usage
# requirements, so header-only users keep working by linking varp::integrators as before.
file(GLOB VARP_INTEGRATORS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(varp_integrators STATIC ${VARP_INTEGRATORS_SOURCES})
add_library(varp::integrators ALIAS varp_integrators)
target_include_directories(varp_integrators PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(varp_integrators PUBLIC cxx_std_20)
target_link_libraries(varp_integrators PUBLIC varp::lib SUNDIALS::cvode_shared SUNDIALS::arkode_shared
                      SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
                      SUNDIALS::sunlinsoldense_shared
                      PRIVATE varp_warnings)
