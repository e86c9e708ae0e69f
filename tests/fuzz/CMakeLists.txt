# libFuzzer harnesses of the file parsers (and, where the CAN library is built, of the CAN
# master's frame intake). Built only with VGT_BUILD_FUZZ, which needs clang: the "fuzz" preset
# compiles everything with -fsanitize=fuzzer-no-link,address,undefined and links each harness
# with -fsanitize=fuzzer. docs/safety.md ("Fuzzing") has the figures of the long runs.
#
# Each harness is a ctest test with the label "fuzz": a short fixed budget over its committed
# seed corpus (corpus/<name>/). New inputs go to a scratch directory in the build tree, so the
# committed corpus only changes when someone merges into it (run-long.sh says how).
set(VGT_FUZZ_TIME 15 CACHE STRING "Seconds each fuzz test runs under ctest")
set(VGT_FUZZ_OPTIONS -timeout=5 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1
  -dict=${CMAKE_CURRENT_SOURCE_DIR}/json.dict)

add_custom_target(vgt_fuzzers)

function(vgt_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBRARIES;INCLUDES" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${target}.cpp ${F_SOURCES})
  target_link_libraries(${target} PRIVATE ${F_LIBRARIES})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${F_INCLUDES})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(vgt_fuzzers ${target})
  set(work "${CMAKE_CURRENT_BINARY_DIR}/work/${name}")
  file(MAKE_DIRECTORY "${work}" "${CMAKE_CURRENT_BINARY_DIR}/artifacts")
  add_test(NAME ${target}
    COMMAND ${target} -max_total_time=${VGT_FUZZ_TIME} ${VGT_FUZZ_OPTIONS}
      -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}-
      "${work}" "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  set_tests_properties(${target} PROPERTIES LABELS "fuzz" TIMEOUT 120)
endfunction()

vgt_add_fuzzer(description LIBRARIES vgt::core)
vgt_add_fuzzer(obstacles LIBRARIES vgt::core)
vgt_add_fuzzer(program LIBRARIES vgt::core)
# The CAN section's parser is Qt-free: built from its source with the core, so this harness
# needs neither Qt nor the CAN library.
vgt_add_fuzzer(can_section
  SOURCES ${PROJECT_SOURCE_DIR}/core/can/src/can_config.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/core/can/include ${PROJECT_SOURCE_DIR}/core/src
  LIBRARIES vgt::core nlohmann_json::nlohmann_json)
# The MCAP reader: binary input, its seeds are small files written by McapWriter (whole, cut).
vgt_add_fuzzer(mcap_reader LIBRARIES vgt::core)

# The CAN master's frame intake needs the CAN library (Qt SerialBus), hence VGT_BUILD_GUI.
if(VGT_BUILD_GUI AND TARGET vgt_can AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_can_frames.cpp)
  vgt_add_fuzzer(can_frames LIBRARIES vgt::can)
endif()
