# The Qt widgets of the operator console (vgt::widgets), thin views over vgt::core.
# Everything here reads a ConsoleState snapshot and writes to a ConsoleCommands sink
# (include/vgt/widgets/console_model.hpp); RuntimeConsole implements both over vgt::Runtime.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Charts 3DCore 3DRender 3DExtras 3DLogic 3DInput)

# The console's model and its runtime adapter, without Qt (vgt::console_backend): the state
# the views read, the commands they write, and RuntimeConsole, which implements both over an
# in-process vgt::Runtime. Its own library, so that the ThreadSanitizer build of the adapter's
# thread tests compiles these three files and not every view.
set(VGT_CONSOLE_BACKEND_SOURCES console_model.cpp console_state_from_snapshot.cpp
  runtime_console.cpp)
list(TRANSFORM VGT_CONSOLE_BACKEND_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/src/")
add_library(vgt_console_backend ${VGT_CONSOLE_BACKEND_SOURCES})
add_library(vgt::console_backend ALIAS vgt_console_backend)
set_target_properties(vgt_console_backend PROPERTIES OUTPUT_NAME vgt-console-backend)
target_include_directories(vgt_console_backend PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(Threads REQUIRED)
target_link_libraries(vgt_console_backend PUBLIC vgt::core Threads::Threads)
vgt_set_warnings(vgt_console_backend)

# The console protocol on DDS (src/remote; docs/distributed.md): the console's remote adapter
# (RemoteConsole, the third ConsoleBackend), and the service that vgt-runtime runs over an
# in-process RuntimeConsole, with the control authority. Without Qt, like the backend above.
if(TARGET vgt::dds)
  add_library(vgt_remote_console src/remote/console_wire.cpp src/remote/console_streams.cpp
    src/remote/control_authority.cpp src/remote/console_service.cpp src/remote/remote_console.cpp)
  add_library(vgt::remote_console ALIAS vgt_remote_console)
  set_target_properties(vgt_remote_console PROPERTIES OUTPUT_NAME vgt-remote-console)
  target_link_libraries(vgt_remote_console PUBLIC vgt::console_backend vgt::dds PRIVATE vgt::dds_types)
  # The core's units (core/src/units.hpp): ROS 2's metres against the model's inches.
  target_include_directories(vgt_remote_console PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
  vgt_set_warnings(vgt_remote_console)
endif()

file(GLOB VGT_WIDGETS_SOURCES CONFIGURE_DEPENDS src/*.cpp src/teleop/*.cpp)
list(REMOVE_ITEM VGT_WIDGETS_SOURCES ${VGT_CONSOLE_BACKEND_SOURCES})
file(GLOB VGT_WIDGETS_HEADERS CONFIGURE_DEPENDS include/vgt/widgets/*.hpp include/vgt/widgets/teleop/*.hpp)
add_library(vgt_widgets ${VGT_WIDGETS_SOURCES} ${VGT_WIDGETS_HEADERS})
add_library(vgt::widgets ALIAS vgt_widgets)
set_target_properties(vgt_widgets PROPERTIES AUTOMOC ON EXPORT_NAME widgets OUTPUT_NAME vgt-widgets)
target_include_directories(vgt_widgets PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(vgt_widgets
  PUBLIC vgt::console_backend vgt::core Qt6::Core Qt6::Gui Qt6::Widgets
  PRIVATE Qt6::Charts Qt6::3DCore Qt6::3DRender Qt6::3DExtras Qt6::3DLogic Qt6::3DInput)
target_link_libraries(vgt_widgets PUBLIC Threads::Threads)
# Teleoperation input (widgets/src/teleop): gamepads through SDL2, the SpaceMouse through
# libspnav. Only their headers are used at build time: the libraries are opened at run time
# (sdl_api.hpp, spnav_api.hpp), so that the console runs without them, with buttons and keys.
find_package(SDL2 REQUIRED)
target_include_directories(vgt_widgets PRIVATE $<TARGET_PROPERTY:SDL2::SDL2,INTERFACE_INCLUDE_DIRECTORIES>)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNAV REQUIRED spnav)
target_include_directories(vgt_widgets PRIVATE ${SPNAV_INCLUDE_DIRS})
vgt_set_warnings(vgt_widgets)
# The Qt3D renderer's shaders, compiled in and read from :/vgt/shaders at run time.
qt_add_resources(vgt_widgets vgt_widgets_shaders PREFIX /vgt/shaders BASE resources/shaders
  FILES resources/shaders/unlit_vertex_color.vert resources/shaders/unlit_vertex_color.frag
  resources/shaders/lit_vertex_color.vert resources/shaders/lit_vertex_color.frag)
