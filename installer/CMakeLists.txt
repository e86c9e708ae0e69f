# Packaging (docs/packaging.md): what is installed besides the
# programs, the CMake package of vgt::core, and CPack, which makes
#   vgt-console_<version>-<rel>_<arch>.deb   the programs, configs, desktop integration, man pages
#   libvgt-dev_<version>-<rel>_<arch>.deb    vgt::core for integrators: library, headers, CMake package
#   vgt-<version>-Linux.tar.gz               everything of both, under one prefix
# This file is included last by the top-level CMakeLists.txt, so every program's target and
# install rule exists here. The version is PROJECT_VERSION, set once at the top.
include(CMakePackageConfigHelpers)

# The release date shown in the man pages, the AppStream release and changelog.Debian.
set(VGT_RELEASE_DATE "2026-12-13")
set(VGT_RELEASE_DATE_RFC2822 "Sun, 13 Dec 2026 12:00:00 +0000")
set(VGT_DEB_RELEASE 1)
set(VGT_MAINTAINER "VGT maintainers <vgt-maintainers@example.invalid>")
set(VGT_APPSTREAM_ID "invalid.example.vgt_console")

# Debian package names; also the per-package documentation folders.
set(VGT_DEB_RUNTIME_NAME vgt-console)
set(VGT_DEB_DEV_NAME libvgt-dev)
set(VGT_RUNTIME_DOCDIR "${CMAKE_INSTALL_DATADIR}/doc/${VGT_DEB_RUNTIME_NAME}")
set(VGT_DEV_DOCDIR "${CMAKE_INSTALL_DATADIR}/doc/${VGT_DEB_DEV_NAME}")

set(gen "${CMAKE_CURRENT_BINARY_DIR}/generated")
file(MAKE_DIRECTORY "${gen}")
find_program(VGT_GZIP gzip)

# gzip -9n: no name and no time stamp in the header, so the packages are reproducible.
function(vgt_gzip_file input output)
  if(VGT_GZIP)
    add_custom_command(OUTPUT "${output}"
      COMMAND "${VGT_GZIP}" -9nc "${input}" > "${output}"
      DEPENDS "${input}" VERBATIM
      COMMENT "Compressing ${output}")
  else()
    message(FATAL_ERROR "gzip is needed to compress the man pages and the changelog")
  endif()
endfunction()

# ------------------------------------------------------------------ the CMake package of vgt::core
get_target_property(VGT_CORE_TYPE vgt_core TYPE)
if(VGT_CORE_TYPE STREQUAL "STATIC_LIBRARY")
  set(VGT_CORE_IS_STATIC 1)
else()
  set(VGT_CORE_IS_STATIC 0)
  message(WARNING "vgt_core is a ${VGT_CORE_TYPE}: the programs then need it at run time, but "
                  "it is packaged in ${VGT_DEB_DEV_NAME} only (see docs/packaging.md)")
endif()
set(VGT_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/vgt")
install(EXPORT vgtTargets NAMESPACE vgt:: DESTINATION "${VGT_CMAKE_DIR}" COMPONENT dev)
configure_package_config_file(cmake/vgtConfig.cmake.in "${gen}/vgtConfig.cmake"
  INSTALL_DESTINATION "${VGT_CMAKE_DIR}")
write_basic_package_version_file("${gen}/vgtConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${gen}/vgtConfig.cmake" "${gen}/vgtConfigVersion.cmake"
  DESTINATION "${VGT_CMAKE_DIR}" COMPONENT dev)

# ------------------------------------------------------------------ data of the programs
install(DIRECTORY "${PROJECT_SOURCE_DIR}/resources/configs/"
  DESTINATION "${CMAKE_INSTALL_DATADIR}/vgt/configs" COMPONENT runtime
  FILES_MATCHING PATTERN "*.json")

# Desktop entry and AppStream metainfo, with the console only: an entry that launches a
# program the package lacks would be a broken menu item (lintian desktop-command-not-in-package).
configure_file("metainfo/${VGT_APPSTREAM_ID}.metainfo.xml.in"
  "${gen}/${VGT_APPSTREAM_ID}.metainfo.xml" @ONLY)
if(TARGET vgt-console)
  install(FILES desktop/vgt-console.desktop
    DESTINATION "${CMAKE_INSTALL_DATADIR}/applications" COMPONENT runtime)
  install(FILES "${gen}/${VGT_APPSTREAM_ID}.metainfo.xml"
    DESTINATION "${CMAKE_INSTALL_DATADIR}/metainfo" COMPONENT runtime)
endif()

# Man pages, one per program that this build makes, with the version and date filled in.
set(VGT_MAN_GZ)
foreach(page vgt-console vgt-sim vgt-drive-sim vgt-runtime)
  configure_file("man/${page}.1" "${gen}/man/${page}.1" @ONLY)
  vgt_gzip_file("${gen}/man/${page}.1" "${gen}/man/${page}.1.gz")
  if(TARGET ${page})
    list(APPEND VGT_MAN_GZ "${gen}/man/${page}.1.gz")
  endif()
endforeach()
install(FILES ${VGT_MAN_GZ} DESTINATION "${CMAKE_INSTALL_MANDIR}/man1" COMPONENT runtime)

# vgt-runtime as a systemd service (installer/systemd; docs/distributed.md): the unit, its
# settings (/etc/default/vgt-runtime) and a Cyclone DDS template for a site network
# (/etc/vgt/cyclonedds.xml). Under the /usr prefix (the packages: CPack installs the .deb's
# tree with DESTDIR and the prefix /usr) they go where Debian keeps them, outside the prefix;
# under any other prefix (cmake --install --prefix DIR, the tarball) below it, so that
# installing into a scratch prefix never writes to the host's /etc.
set(VGT_RUNTIME_CONFFILES /etc/default/vgt-runtime /etc/vgt/cyclonedds.xml)
if(TARGET vgt-runtime)
  set(sd "${CMAKE_CURRENT_SOURCE_DIR}/systemd")
  install(CODE "
    if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
      set(vgt_etc /etc)
      set(vgt_units /lib/systemd/system)
    else()
      set(vgt_etc \"\${CMAKE_INSTALL_PREFIX}/etc\")
      set(vgt_units \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\")
    endif()
    set(vgt_mode PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
    file(INSTALL \"${sd}/vgt-runtime.service\" DESTINATION \"\${vgt_units}\" \${vgt_mode})
    file(INSTALL \"${sd}/vgt-runtime.default\" DESTINATION \"\${vgt_etc}/default\"
         RENAME vgt-runtime \${vgt_mode})
    file(INSTALL \"${sd}/cyclonedds.xml\" DESTINATION \"\${vgt_etc}/vgt\" \${vgt_mode})
  " COMPONENT runtime)
  # dpkg keeps an administrator's changes to them on upgrade (lintian: file-in-etc-not-marked-
  # as-conffile).
  list(JOIN VGT_RUNTIME_CONFFILES "\n" conffiles)
  file(WRITE "${gen}/conffiles" "${conffiles}\n")
endif()

# Icon: the SVG as drawn, and PNG sizes rendered from it at build time by a small Qt SVG
# program (tools/svg2png.cpp); without Qt SVG, by rsvg-convert (Debian librsvg2-bin).
set(VGT_ICON_SVG "${PROJECT_SOURCE_DIR}/resources/icons/vgt-console.svg")
set(VGT_ICON_SIZES 16 22 24 32 48 64 128 256)
install(FILES "${VGT_ICON_SVG}"
  DESTINATION "${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps" COMPONENT runtime)
set(VGT_SVG2PNG)
if(VGT_BUILD_GUI)
  find_package(Qt6 6.4 QUIET COMPONENTS Gui Svg)
endif()
if(TARGET Qt6::Svg)
  add_executable(vgt-svg2png tools/svg2png.cpp)
  target_link_libraries(vgt-svg2png PRIVATE Qt6::Gui Qt6::Svg)
  vgt_set_warnings(vgt-svg2png)
  set(VGT_SVG2PNG "$<TARGET_FILE:vgt-svg2png>")
  set(VGT_SVG2PNG_DEP vgt-svg2png)
  set(VGT_ICON_RENDERER "Qt SVG (installer/tools/svg2png.cpp)")
else()
  find_program(VGT_RSVG_CONVERT rsvg-convert)
  if(VGT_RSVG_CONVERT)
    set(VGT_ICON_RENDERER "rsvg-convert")
  endif()
endif()
set(VGT_ICON_PNGS)
if(VGT_SVG2PNG OR VGT_RSVG_CONVERT)
  foreach(size IN LISTS VGT_ICON_SIZES)
    set(png "${gen}/icons/${size}x${size}/vgt-console.png")
    if(VGT_SVG2PNG)
      set(render_cmd ${VGT_SVG2PNG} "${VGT_ICON_SVG}" "${png}" ${size})
    else()
      set(render_cmd ${VGT_RSVG_CONVERT} -w ${size} -h ${size} -o "${png}" "${VGT_ICON_SVG}")
    endif()
    add_custom_command(OUTPUT "${png}"
      COMMAND ${CMAKE_COMMAND} -E make_directory "${gen}/icons/${size}x${size}"
      COMMAND ${render_cmd}
      DEPENDS "${VGT_ICON_SVG}" ${VGT_SVG2PNG_DEP} VERBATIM
      COMMENT "Rendering the ${size}x${size} icon with ${VGT_ICON_RENDERER}")
    install(FILES "${png}" DESTINATION "${CMAKE_INSTALL_DATADIR}/icons/hicolor/${size}x${size}/apps"
      COMPONENT runtime)
    list(APPEND VGT_ICON_PNGS "${png}")
  endforeach()
else()
  message(WARNING "Neither Qt SVG nor rsvg-convert found: the packages get the SVG icon only")
endif()

# Debian documentation of each package: the machine-readable copyright file and the changelog.
set(CPACK_DEBIAN_FULL_VERSION "${PROJECT_VERSION}-${VGT_DEB_RELEASE}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${VGT_MAINTAINER}")
configure_file(debian/copyright.in "${gen}/copyright" @ONLY)
configure_file(debian/changelog.in "${gen}/changelog.Debian" @ONLY)
vgt_gzip_file("${gen}/changelog.Debian" "${gen}/changelog.Debian.gz")
install(FILES "${gen}/copyright" "${gen}/changelog.Debian.gz"
  DESTINATION "${VGT_RUNTIME_DOCDIR}" COMPONENT runtime)
install(FILES "${gen}/copyright" "${gen}/changelog.Debian.gz"
  DESTINATION "${VGT_DEV_DOCDIR}" COMPONENT dev)
# Lintian overrides, each with its reason (docs/packaging.md).
foreach(pkg ${VGT_DEB_RUNTIME_NAME} ${VGT_DEB_DEV_NAME})
  if(pkg STREQUAL VGT_DEB_DEV_NAME)
    set(comp dev)
  else()
    set(comp runtime)
  endif()
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/lintian-overrides/${pkg}")
    install(FILES "lintian-overrides/${pkg}" DESTINATION "${CMAKE_INSTALL_DATADIR}/lintian/overrides"
      COMPONENT ${comp})
  endif()
endforeach()

add_custom_target(vgt_install_data ALL
  DEPENDS "${gen}/man/vgt-console.1.gz" "${gen}/man/vgt-sim.1.gz" "${gen}/man/vgt-drive-sim.1.gz"
          "${gen}/man/vgt-runtime.1.gz"
          ${VGT_ICON_PNGS} "${gen}/changelog.Debian.gz"
  COMMENT "Man pages, icons and Debian documentation for the packages")

# ------------------------------------------------------------------ CPack
set(CPACK_PACKAGE_NAME vgt)
set(CPACK_PACKAGE_VENDOR "The VGT project")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_HOMEPAGE_URL "${PROJECT_HOMEPAGE_URL}")
set(CPACK_PACKAGE_CONTACT "${VGT_MAINTAINER}")
set(CPACK_RESOURCE_FILE_LICENSE "${PROJECT_SOURCE_DIR}/LICENSE")
set(CPACK_GENERATOR "DEB;TGZ")
set(CPACK_SOURCE_GENERATOR "")
# Stripped as dh_strip does (installer/cpack-strip.cmake, run on the staged tree before each
# package is made): executables and shared objects --strip-unneeded, static libraries
# --strip-debug, both without .comment and .note.
set(CPACK_STRIP_FILES OFF)
set(CPACK_PRE_BUILD_SCRIPTS "${CMAKE_CURRENT_SOURCE_DIR}/cpack-strip.cmake")
set(CPACK_VGT_STRIP "${CMAKE_STRIP}")
# Per-generator settings at cpack time (the Debian summary line).
set(CPACK_PROJECT_CONFIG_FILE "${CMAKE_CURRENT_SOURCE_DIR}/cpack-project-config.cmake")
set(CPACK_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS
  OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_THREADS 1)

# Components: "dev" is the -dev package; everything else (the programs' install rules, which
# have no component, and the "runtime" data above) is the console package.
get_cmake_property(VGT_ALL_COMPONENTS COMPONENTS)
set(CPACK_COMPONENTS_ALL ${VGT_ALL_COMPONENTS})
set(CPACK_COMPONENTS_GROUPING ONE_PER_GROUP)
foreach(comp IN LISTS VGT_ALL_COMPONENTS)
  string(TOUPPER "${comp}" COMP)
  if(comp STREQUAL "dev")
    set(CPACK_COMPONENT_${COMP}_GROUP dev)
  else()
    set(CPACK_COMPONENT_${COMP}_GROUP console)
  endif()
endforeach()

# TGZ: one archive of all components.
set(CPACK_ARCHIVE_COMPONENT_INSTALL OFF)

# DEB: one package per group.
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE ${VGT_DEB_RELEASE})
set(CPACK_DEBIAN_PACKAGE_SOURCE vgt)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "${PROJECT_HOMEPAGE_URL}")
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)

set(CPACK_DEBIAN_CONSOLE_PACKAGE_NAME ${VGT_DEB_RUNTIME_NAME})
set(CPACK_DEBIAN_CONSOLE_PACKAGE_SECTION science)
# The shared libraries the programs link come from dpkg-shlibdeps. Qt also loads plugins,
# which dpkg-shlibdeps cannot see. In Debian 12 the ones the programs need ship inside the
# library packages: the xcb and offscreen platforms in libqt6gui6, the socketcan and
# virtualcan bus plugins in libqt6serialbus6, the OpenGL and RHI renderers of Qt 3D in
# libqt63drender6 (there is no separate serialbus plugin package, and qt6-qpa-plugins holds
# only the VNC platform). Each plugin package is named here unless a packaged program
# already links its library, in which case dpkg-shlibdeps lists it.
set(CPACK_DEBIAN_CONSOLE_PACKAGE_SHLIBDEPS ON)
if(TARGET vgt-runtime)
  set(CPACK_DEBIAN_CONSOLE_PACKAGE_CONTROL_EXTRA "${gen}/conffiles")
  set(CPACK_DEBIAN_CONSOLE_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
endif()
function(vgt_collect_links target out)  # every target a target links, transitively
  set(seen ${${out}})
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue t)
    string(REGEX REPLACE "^Qt::" "Qt6::" t "${t}")
    if(t IN_LIST seen)
      continue()
    endif()
    # Names are kept even when the target is not visible here (imported targets are local to
    # the directory that found them), only their own links are then unknown.
    list(APPEND seen ${t})
    if(NOT TARGET ${t})
      continue()
    endif()
    get_target_property(imported ${t} IMPORTED)
    get_target_property(type ${t} TYPE)
    set(links)
    if(NOT imported AND NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(links ${t} LINK_LIBRARIES)
    endif()
    get_target_property(ilinks ${t} INTERFACE_LINK_LIBRARIES)
    foreach(l IN LISTS links ilinks)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
      if(TARGET ${l})
        get_target_property(aliased ${l} ALIASED_TARGET)
        if(aliased)
          set(l ${aliased})
        endif()
        list(APPEND queue ${l})
      elseif(l MATCHES "^[A-Za-z0-9_]+::[A-Za-z0-9_]+$")
        list(APPEND queue ${l})
      endif()
    endforeach()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()
set(VGT_PACKAGED_LINKS)
foreach(program vgt-console vgt-sim vgt-drive-sim vgt-runtime)
  if(TARGET ${program})
    vgt_collect_links(${program} VGT_PACKAGED_LINKS)
  endif()
endforeach()
set(VGT_DEB_QT_DEPENDS)
macro(vgt_plugin_depends needed_by qt_target package)
  set(_needed FALSE)
  foreach(_p ${needed_by})
    if(TARGET ${_p})
      set(_needed TRUE)
    endif()
  endforeach()
  if(_needed AND NOT ${qt_target} IN_LIST VGT_PACKAGED_LINKS)
    list(APPEND VGT_DEB_QT_DEPENDS "${package} (>= 6.4)")
  endif()
endmacro()
vgt_plugin_depends("vgt-console" Qt6::Gui libqt6gui6)                    # platforms
vgt_plugin_depends("vgt-console" Qt6::3DRender libqt63drender6)          # Qt 3D renderers
vgt_plugin_depends("vgt-console;vgt-drive-sim;vgt-runtime" Qt6::SerialBus libqt6serialbus6)  # CAN buses
# The teleoperation input opens SDL2 (gamepads) and libspnav (the SpaceMouse) at run time
# (widgets/src/teleop/sdl_api.hpp), which dpkg-shlibdeps cannot see: they are declared here.
if(TARGET vgt-console)
  list(APPEND VGT_DEB_QT_DEPENDS "libsdl2-2.0-0 (>= 2.26)" "libspnav0 (>= 1.0)")
endif()
list(JOIN VGT_DEB_QT_DEPENDS ", " CPACK_DEBIAN_CONSOLE_PACKAGE_DEPENDS)
if(VGT_DEB_QT_DEPENDS)
  message(STATUS "vgt-console package: Depends from dpkg-shlibdeps, plus ${CPACK_DEBIAN_CONSOLE_PACKAGE_DEPENDS}")
endif()
if(TARGET vgt-console)
  # Not needed to run on X11 or Wayland, but the usual companions of a Qt 6 desktop program:
  # the VNC platform and the Qt 3D geometry loaders (for meshes from files), and the SVG
  # image plugin for the scalable icon.
  # spacenavd: the daemon the SpaceMouse input talks to (--input spacemouse); its library
  # (libspnav0) and SDL2 (libsdl2-2.0-0, gamepads) are in Depends (above).
  set(CPACK_DEBIAN_CONSOLE_PACKAGE_RECOMMENDS "qt6-qpa-plugins, libqt6svg6, spacenavd")
  set(CPACK_DEBIAN_CONSOLE_PACKAGE_SUGGESTS "qt6-3d-defaultgeometryloader-plugin")
endif()
# The first line is the Debian summary (cpack-project-config.cmake keeps CPack from putting
# the project description in front of it).
set(CPACK_DEBIAN_CONSOLE_DESCRIPTION
"operator console for variable-geometry-truss manipulators
The VGT operator console drives truss manipulators built from
variable-geometry-truss modules, such as the SERS deployment manipulator,
through the kinematics of their virtual serial chain: Cartesian and joint
jogging with a deadman and an E-stop, a live 3D view of the real truss, joint
and limit readouts, and waypoint teaching and playback, on a simulated
manipulator or on CANopen (CiA 402) drives over a CAN bus.
.
The package also contains vgt-sim, the command-line kinematics and headless
simulation tool, vgt-drive-sim, an emulator of the CANopen drives, and
vgt-runtime, the control loop as a headless service next to the bus, which
consoles on other machines connect to over DDS, with its systemd unit.")

set(CPACK_DEBIAN_DEV_PACKAGE_NAME ${VGT_DEB_DEV_NAME})
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4), nlohmann-json3-dev (>= 3.10)")
set(CPACK_DEBIAN_DEV_DESCRIPTION
"kinematics core of the VGT operator console (development files)
vgt::core is the Qt-free C++20 library under the VGT operator console: the
manipulator description format, the virtual serial kinematics of truss
manipulators built from double-octahedral and planar variable-geometry-truss
modules, module forward and inverse kinematics and the resolved-rate
controller.
.
This package contains the static library, its headers and the CMake package:
find_package(vgt) gives the target vgt::core.")

include(CPack)

# ------------------------------------------------------------------ installed smoke tests
# Builds the packages with cpack, extracts the .deb files into a scratch root and runs the
# installed programs, then lintian (installer/smoke-test.sh). Packages are made from
# ordinary builds, so a sanitizer build skips it.
if(VGT_BUILD_TESTS)
  find_program(VGT_CPACK cpack HINTS "${CMAKE_COMMAND}/..")
  find_program(VGT_DPKG dpkg)
  find_program(VGT_DPKG_DEB dpkg-deb)
  find_program(VGT_DPKG_SHLIBDEPS dpkg-shlibdeps)
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    message(STATUS "installer.smoke: not registered in a sanitizer build")
  elseif(VGT_CPACK AND VGT_DPKG AND VGT_DPKG_DEB AND VGT_DPKG_SHLIBDEPS)
    add_test(NAME installer.smoke
      COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/smoke-test.sh"
        --build-dir "${PROJECT_BINARY_DIR}"
        --work-dir "${CMAKE_CURRENT_BINARY_DIR}/smoke"
        --cpack "${VGT_CPACK}"
        --cmake "${CMAKE_COMMAND}"
        --consumer "${PROJECT_SOURCE_DIR}/tests/consumer/project")
    set_tests_properties(installer.smoke PROPERTIES
      LABELS "installer"
      TIMEOUT 900
      RESOURCE_LOCK vgt_install_tree
      SKIP_RETURN_CODE 77)
  else()
    message(STATUS "installer.smoke: not registered (needs cpack, dpkg, dpkg-deb and dpkg-shlibdeps)")
  endif()
endif()
