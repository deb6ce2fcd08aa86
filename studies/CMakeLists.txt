# varp::studies: configuration, scenario catalog, flight runner and the studies; `varp` command.
file(GLOB VARP_STUDIES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM VARP_STUDIES_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(varp_studies STATIC ${VARP_STUDIES_SOURCES})
add_library(varp::studies ALIAS varp_studies)
target_include_directories(varp_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(varp_studies PUBLIC varp::integrators NLopt::nlopt Boost::program_options Threads::Threads
                      PRIVATE varp_warnings)
target_compile_definitions(varp_studies PUBLIC VARP_VERSION="${PROJECT_VERSION}"
                           PRIVATE VARP_PLOTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plots")
if(MPI_CXX_FOUND)
  target_link_libraries(varp_studies PUBLIC MPI::MPI_CXX)
  target_compile_definitions(varp_studies PUBLIC VARP_HAVE_MPI=1)
endif()

add_executable(varp main.cpp)
target_link_libraries(varp PRIVATE varp::studies varp_warnings)
set_target_properties(varp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
