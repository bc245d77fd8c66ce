file(GLOB_RECURSE QUICKSAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(quicksand STATIC ${QUICKSAND_SOURCES})
target_include_directories(quicksand PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(quicksand SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(quicksand PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES})
target_compile_definitions(quicksand PUBLIC QUICKSAND_VERSION_STRING="${PROJECT_VERSION}" ${HDF5_DEFINITIONS})

# The build's description (`dem --version`, every output's engine_build):
# the commit, captured at every build (a custom target is always out of date;
# the script rewrites the header only when the commit or its dirty mark
# changed, and only src/version.cpp includes it), and the build type.
set(quicksand_generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(quicksand_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${quicksand_generated}/quicksand/build_info.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${quicksand_generated}/quicksand/build_info.hpp
  VERBATIM)
add_dependencies(quicksand quicksand_build_info)
target_include_directories(quicksand PRIVATE ${quicksand_generated})
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp APPEND PROPERTY
             COMPILE_DEFINITIONS "QUICKSAND_BUILD_TYPE=\"$<CONFIG>\"")

add_executable(dem app/main.cpp)
target_link_libraries(dem PRIVATE quicksand)
