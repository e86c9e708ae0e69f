# Benchmarks of the controller step, with the KDL and "traditional" (Eq. 2)
# baselines in the same binary. Not part of ctest: run build/<preset>/tests/bench/vgt_controller_bench.
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)
add_executable(vgt_controller_bench bench_controller.cpp)
target_include_directories(vgt_controller_bench PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(vgt_controller_bench PRIVATE vgt::core benchmark::benchmark ${orocos_kdl_LIBRARIES})
# Part/Spectrum times a private header (controller/task_spectrum.hpp).
target_include_directories(vgt_controller_bench PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_compile_definitions(vgt_controller_bench PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vgt_set_warnings(vgt_controller_bench)

# The control cycle with and without the session recording (docs/performance.md, "Recording").
add_executable(vgt_recording_bench bench_recording.cpp)
target_link_libraries(vgt_recording_bench PRIVATE vgt::core benchmark::benchmark)
vgt_set_warnings(vgt_recording_bench)

# The MCAP writer's message rate and the reader's open (summary and scan paths). Not part of
# ctest: run build/<preset>/tests/bench/vgt_mcap_bench.
add_executable(vgt_mcap_bench bench_mcap.cpp)
target_link_libraries(vgt_mcap_bench PRIVATE vgt::core benchmark::benchmark)
vgt_set_warnings(vgt_mcap_bench)

# One publish of the runtime's ROS 2 topics (docs/distributed.md, "Cost"), when core/dds is built.
if(TARGET vgt_dds)
  add_executable(vgt_dds_bench bench_dds.cpp)
  target_link_libraries(vgt_dds_bench PRIVATE vgt::dds vgt::dds_types vgt::core benchmark::benchmark)
  vgt_set_warnings(vgt_dds_bench)
endif()

# Command-to-bus latency over loopback DDS, with a console in a process of its own
# (remote_pinger.cpp), and the same commands posted in-process (docs/performance.md,
# "Distributed operation"). Not part of ctest: run build/<preset>/tests/bench/vgt_remote_latency_bench.
if(TARGET vgt::remote_console)
  add_executable(vgt_remote_pinger remote_pinger.cpp)
  target_link_libraries(vgt_remote_pinger PRIVATE vgt::remote_console vgt::dds_types)
  # Its start-up is the test jogger's (tests/dds/remote_console_driver.hpp).
  target_include_directories(vgt_remote_pinger PRIVATE ${PROJECT_SOURCE_DIR}/tests/dds)
  vgt_set_warnings(vgt_remote_pinger)

  add_executable(vgt_remote_latency_bench bench_remote_latency.cpp)
  target_link_libraries(vgt_remote_latency_bench PRIVATE vgt::remote_console vgt::dds_types
                        vgt::core benchmark::benchmark)
  target_include_directories(vgt_remote_latency_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/dds)
  target_compile_definitions(vgt_remote_latency_bench PRIVATE
                             VGT_REMOTE_PINGER="$<TARGET_FILE:vgt_remote_pinger>")
  add_dependencies(vgt_remote_latency_bench vgt_remote_pinger)
  vgt_set_warnings(vgt_remote_latency_bench)
endif()
