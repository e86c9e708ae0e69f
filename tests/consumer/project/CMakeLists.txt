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
