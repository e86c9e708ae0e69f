# The Qt widgets of the operator console (vgt::widgets), thin views over vgt::core.
# Everything here reads a ConsoleState snapshot and writes to a ConsoleCommands sink
# (include/vgt/widgets/console_model.hpp); nothing here knows the runtime's internals.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Charts 3DCore 3DRender 3DExtras 3DLogic 3DInput)

file(GLOB VGT_WIDGETS_SOURCES CONFIGURE_DEPENDS src/*.cpp)
file(GLOB VGT_WIDGETS_HEADERS CONFIGURE_DEPENDS include/vgt/widgets/*.hpp)
add_library(vgt_widgets ${VGT_WIDGETS_SOURCES} ${VGT_WIDGETS_HEADERS})
add_library(vgt::widgets ALIAS vgt_widgets)
set_target_properties(vgt_widgets PROPERTIES AUTOMOC ON EXPORT_NAME widgets OUTPUT_NAME vgt-widgets)
target_include_directories(vgt_widgets PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(vgt_widgets
  PUBLIC vgt::core Qt6::Core Qt6::Gui Qt6::Widgets
  PRIVATE Qt6::Charts Qt6::3DCore Qt6::3DRender Qt6::3DExtras Qt6::3DLogic Qt6::3DInput)
find_package(Threads REQUIRED)
target_link_libraries(vgt_widgets PUBLIC Threads::Threads)
vgt_set_warnings(vgt_widgets)

# The adapter to the controller runtime (issue 4). Off until the runtime is merged: then
# configure with -DVGT_CONSOLE_USE_RUNTIME=ON and the console and tests/gui use it.
option(VGT_CONSOLE_USE_RUNTIME "Build the console's adapter to vgt::Runtime (needs core/include/vgt/runtime)" OFF)
if(VGT_CONSOLE_USE_RUNTIME)
  if(NOT EXISTS "${PROJECT_SOURCE_DIR}/core/include/vgt/runtime/runtime.hpp")
    message(FATAL_ERROR "VGT_CONSOLE_USE_RUNTIME=ON but core/include/vgt/runtime/runtime.hpp does not exist")
  endif()
  target_sources(vgt_widgets PRIVATE src/runtime/runtime_console.cpp)
  target_compile_definitions(vgt_widgets PUBLIC VGT_CONSOLE_HAS_RUNTIME=1)
endif()
