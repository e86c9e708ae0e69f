# Each suite lives in its own folder with its own CMakeLists.txt. The list is explicit, so that a
# deleted suite is a configure error and not a silently smaller test run.
find_package(GTest REQUIRED)
include(GoogleTest)

set(VGT_TEST_SUITES unit cli urdf controller runtime recording consumer)
if(VGT_BUILD_GUI)
  # These need Qt: the CAN backend (Qt SerialBus) and the console.
  list(APPEND VGT_TEST_SUITES can gui)
endif()
if(TARGET vgt_dds)
  # The DDS layer, when Cyclone DDS was found (VGT_BUILD_DDS).
  list(APPEND VGT_TEST_SUITES dds)
endif()
foreach(suite IN LISTS VGT_TEST_SUITES)
  add_subdirectory(${suite})
endforeach()
# libFuzzer harnesses: clang only (the "fuzz" preset).
option(VGT_BUILD_FUZZ "Build the libFuzzer harnesses in tests/fuzz (needs clang)" OFF)
if(VGT_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VGT_BUILD_FUZZ needs clang (libFuzzer); use the fuzz preset: cmake --preset fuzz")
  endif()
  add_subdirectory(fuzz)
endif()
if(VGT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
