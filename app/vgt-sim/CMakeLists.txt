# The subcommands of vgt-sim, built once as a library: the program, the stand-alone jog runner
# and the tests (which drive `jog` without the program's main()) link the same objects.
add_library(vgt_sim_cli STATIC
  cli.cpp
  export.cpp
  jog.cpp
  jog_checks.cpp
  jog_options.cpp
  jog_report.cpp
  jog_runtime.cpp
  jog_trace.cpp
  jog_virtual.cpp
  urdf.cpp)
target_include_directories(vgt_sim_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vgt_sim_cli PUBLIC vgt::core nlohmann_json::nlohmann_json)
vgt_set_warnings(vgt_sim_cli)

add_executable(vgt-sim main.cpp)
target_link_libraries(vgt-sim PRIVATE vgt_sim_cli)
# `jog --backend can` needs the Qt-based CAN library; a build without Qt (VGT_BUILD_GUI=OFF)
# still builds vgt-sim, and then refuses --backend can with a clear message.
if(TARGET vgt_can)
  target_link_libraries(vgt-sim PRIVATE vgt::can)
  target_compile_definitions(vgt-sim PRIVATE VGT_SIM_HAS_CAN=1)
endif()
vgt_set_warnings(vgt-sim)
install(TARGETS vgt-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
