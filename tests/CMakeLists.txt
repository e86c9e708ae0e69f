# Each suite lives in its own folder with its own CMakeLists.txt; a folder is picked up when
# it exists, so suites can be added without touching this file.
find_package(GTest REQUIRED)
include(GoogleTest)

foreach(suite unit cli controller runtime can gui consumer)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt")
    add_subdirectory(${suite})
  endif()
endforeach()
if(VGT_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
