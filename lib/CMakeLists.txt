# varp::lib: the model. Header-only so that the hot loop (right-hand side, allocation) inlines.
add_library(varp_lib INTERFACE)
add_library(varp::lib ALIAS varp_lib)
target_include_directories(varp_lib INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(varp_lib INTERFACE Eigen3::Eigen)
target_compile_features(varp_lib INTERFACE cxx_std_20)
