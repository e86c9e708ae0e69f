# GUI tests (label "gui"). Two executables:
#  - vgt_gui_tests: scene/camera logic and widget tests on the `offscreen` platform, driving the
#    console on the real runtime (vgt::Runtime, the resolved-rate controller, the simulated
#    backend) in virtual time, the start-up (a CAN bus nobody serves), and the whole-window
#    screenshot, the truss view's renderers alone (the painter, the Qt3D renderer's shader
#    resources and the fallback without them) and the self-test's count of events by kind;
#  - vgt_gui_render_tests: the Qt3D view, which needs a real X server (Qt 6.4's Qt3D does not
#    render on `offscreen`), so ctest runs it under xvfb-run with Mesa llvmpipe.
# Every run writes its PNGs to ${CMAKE_BINARY_DIR}/gui-artifacts for CI to show. Goldens are in
# goldens/; VGT_UPDATE_GOLDENS=1 rewrites them from the current run.
find_package(Qt6 6.4 REQUIRED COMPONENTS Test Widgets Network Charts)
set(VGT_GUI_ARTIFACTS "${CMAKE_BINARY_DIR}/gui-artifacts")
file(MAKE_DIRECTORY "${VGT_GUI_ARTIFACTS}")
# Under the asan preset: suppress the leaks of Mesa, fontconfig and Qt3D (lsan.supp).
set(VGT_GUI_LSAN "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")

function(vgt_gui_test target)
  add_executable(${target} ${ARGN} gui_test_main.cpp gui_test_support.cpp fake_console.cpp)
  target_link_libraries(${target} PRIVATE vgt_console_app vgt::widgets vgt::core Qt6::Test Qt6::Network Qt6::Charts GTest::gtest)
  target_compile_definitions(${target} PRIVATE
    VGT_GUI_ARTIFACTS="${VGT_GUI_ARTIFACTS}" VGT_GUI_GOLDENS="${CMAKE_CURRENT_SOURCE_DIR}/goldens"
    VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  vgt_set_warnings(${target})
endfunction()

vgt_gui_test(vgt_gui_tests test_scene.cpp test_console.cpp test_hold_to_run.cpp test_startup.cpp test_recovery_console.cpp
  test_renderers.cpp test_self_test.cpp
  test_view_jog_panel.cpp test_view_toolbar_status.cpp test_view_readouts_events.cpp
  test_view_waypoints_charts_scene.cpp test_runtime_console_state.cpp test_layout.cpp
  test_cell_editor.cpp test_replay.cpp test_replay_clock.cpp test_replay_recording.cpp test_replay_settings.cpp replay_fixture.cpp)
target_compile_definitions(vgt_gui_tests PRIVATE VGT_GUI_PLATFORM="offscreen")
gtest_discover_tests(vgt_gui_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "gui" ENVIRONMENT "QT_QPA_PLATFORM=offscreen;${VGT_GUI_LSAN}")

# The console over a vgt-runtime in another process (--connect), on a DDS domain of its own.
if(TARGET vgt-runtime)
  vgt_gui_test(vgt_remote_gui_tests test_remote_window.cpp)
  target_compile_definitions(vgt_remote_gui_tests PRIVATE VGT_GUI_PLATFORM="offscreen"
                             VGT_RUNTIME="$<TARGET_FILE:vgt-runtime>")
  add_dependencies(vgt_remote_gui_tests vgt-runtime)
  gtest_discover_tests(vgt_remote_gui_tests DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "gui" ENVIRONMENT "QT_QPA_PLATFORM=offscreen;${VGT_GUI_LSAN}")
endif()

# Teleoperation input: the gamepad through SDL's virtual joystick, the SpaceMouse through the
# real libspnav against an emulated spacenavd.
vgt_gui_test(vgt_teleop_tests test_teleop_gamepad.cpp test_teleop_spacemouse.cpp test_teleop_console.cpp
             test_teleop_libraries.cpp)
find_package(SDL2 REQUIRED)
target_link_libraries(vgt_teleop_tests PRIVATE SDL2::SDL2)
target_compile_definitions(vgt_teleop_tests PRIVATE VGT_GUI_PLATFORM="offscreen")
gtest_discover_tests(vgt_teleop_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "gui" ENVIRONMENT "QT_QPA_PLATFORM=offscreen;${VGT_GUI_LSAN}")
# ... and the console opens both libraries at run time, so it runs where they are missing: its
# ELF must not need them (nor libX11, which only libspnav's X11 protocol brought in).
add_test(NAME teleop.console_needs_neither_input_library
  COMMAND sh -c "readelf -d \"$1\" | grep -q NEEDED && ! readelf -d \"$1\" | grep -E 'NEEDED.*(SDL2|spnav|libX11)'"
          sh $<TARGET_FILE:vgt-console>)
set_tests_properties(teleop.console_needs_neither_input_library PROPERTIES LABELS "gui")

# The console's runtime adapter in its threaded mode (no Qt event loop, no display): the
# runtime's loop and connector threads against the UI thread's calls. Label tsan-console: the
# tsan preset's build runs it under ThreadSanitizer (tsan.supp: Qt is not instrumented).
add_executable(vgt_console_thread_tests test_runtime_console_threads.cpp)
target_link_libraries(vgt_console_thread_tests PRIVATE vgt::console_backend vgt::core GTest::gtest GTest::gtest_main)
vgt_set_warnings(vgt_console_thread_tests)
# One ctest entry for the whole binary: gtest_discover_tests would split the list-valued
# LABELS and ENVIRONMENT below into separate properties.
add_test(NAME gui.console_threads COMMAND vgt_console_thread_tests)
set_tests_properties(gui.console_threads PROPERTIES LABELS "gui;tsan-console" TIMEOUT 300
  ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp;${VGT_GUI_LSAN}")

vgt_gui_test(vgt_gui_render_tests test_render3d.cpp)
target_compile_definitions(vgt_gui_render_tests PRIVATE VGT_GUI_PLATFORM="xcb")
find_program(XVFB_RUN xvfb-run)
# Under ASan, Mesa's llvmpipe JIT and Qt3D's renderer plugin leak allocations from code that
# has no module name, so no suppression file can name them. Leak detection is therefore off
# for the two Xvfb tests only; every other ASan check stays on, and the offscreen GUI tests
# keep leak detection with the suppressions above.
set(VGT_GUI_XVFB_ASAN "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
if(XVFB_RUN)
  add_test(NAME gui.render3d
    COMMAND ${XVFB_RUN} -a -s "-screen 0 1600x1000x24" $<TARGET_FILE:vgt_gui_render_tests>)
  set_tests_properties(gui.render3d PROPERTIES LABELS "gui;xvfb" TIMEOUT 300
    ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1;QT_QPA_PLATFORM=xcb;${VGT_GUI_XVFB_ASAN}")
  # The console's own smoke test: start on the runtime, enable, jog {P} for 3 s (--measure),
  # render, screenshot (the README's picture, tests/gui/update-doc-images.sh), exit 0. It
  # fails, too, when the output shows no Qt3D frames, {P} not having moved an inch, or a 3D view
  # under 100 px wide or high (the keys themselves: test_self_test.cpp).
  add_test(NAME gui.self_test
    COMMAND ${XVFB_RUN} -a -s "-screen 0 1600x1000x24" $<TARGET_FILE:vgt-console>
            --self-test ${VGT_GUI_ARTIFACTS}/console-selftest.png --size 1280x720 --measure 3)
  set_tests_properties(gui.self_test PROPERTIES LABELS "gui;xvfb" TIMEOUT 120
    FAIL_REGULAR_EXPRESSION "\"renderer\": \"painter\"|\"fps\": 0\\.0,|\"jogged_in\": 0\\.|\"view_(width|height)\": [0-9]?[0-9],"
    ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1;QT_QPA_PLATFORM=xcb;${VGT_GUI_XVFB_ASAN}")
else()
  message(WARNING "xvfb-run not found: the Qt3D screenshot tests are not registered")
endif()
add_test(NAME gui.version COMMAND vgt-console --version)
set_tests_properties(gui.version PROPERTIES LABELS "gui" PASS_REGULAR_EXPRESSION "vgt-console [0-9]+\\.[0-9]+\\.[0-9]+")
