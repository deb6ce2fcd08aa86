# varp::model: SO(3) and the Lie state (lie/), the vehicle, eq. (26), allocation, disturbances and
# targets (model/), the control laws (control/) and the plants as systems (loops/). Header-only,
# Eigen only, so that the hot loop (right-hand side, allocation) inlines.
add_library(varp_model INTERFACE)
add_library(varp::model ALIAS varp_model)
set_target_properties(varp_model PROPERTIES EXPORT_NAME model)
target_include_directories(varp_model INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(varp_model INTERFACE Eigen3::Eigen)
target_compile_features(varp_model INTERFACE cxx_std_20)

add_subdirectory(sim)  # varp::sim: configuration, registries, one flight and its outputs
