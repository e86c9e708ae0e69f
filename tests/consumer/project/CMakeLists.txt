# A stand-alone integrator project: it knows nothing of the VGT source tree and finds the
# installed core with find_package(vgt), exactly as a user of the -dev package would.
cmake_minimum_required(VERSION 3.25)
project(vgt_consumer LANGUAGES CXX)

find_package(vgt 0.1 REQUIRED)
if(NOT TARGET vgt::core)
  message(FATAL_ERROR "find_package(vgt) did not define vgt::core")
endif()

add_executable(vgt_consumer main.cpp)
target_link_libraries(vgt_consumer PRIVATE vgt::core)

# Every installed header compiles on its own: none needs a header the package lacks, or one
# included before it.
get_target_property(vgt_include_dirs vgt::core INTERFACE_INCLUDE_DIRECTORIES)
set(vgt_headers)
foreach(dir IN LISTS vgt_include_dirs)
  if(EXISTS "${dir}/vgt/version.hpp")
    file(GLOB_RECURSE vgt_headers RELATIVE "${dir}" "${dir}/vgt/*.hpp")
  endif()
endforeach()
if(NOT vgt_headers)
  message(FATAL_ERROR "no installed headers under the include directories of vgt::core: "
                      "${vgt_include_dirs}")
endif()
set(header_sources)
foreach(h IN LISTS vgt_headers)
  string(MAKE_C_IDENTIFIER "${h}" name)
  set(src "${CMAKE_CURRENT_BINARY_DIR}/headers/${name}.cpp")
  file(CONFIGURE OUTPUT "${src}" CONTENT "#include <${h}>\n")
  list(APPEND header_sources "${src}")
endforeach()
add_library(vgt_consumer_headers OBJECT ${header_sources})
target_link_libraries(vgt_consumer_headers PRIVATE vgt::core)
add_dependencies(vgt_consumer vgt_consumer_headers)
list(LENGTH vgt_headers count)
message(STATUS "vgt_consumer: ${count} installed headers, each compiled on its own")
