# CPACK_PROJECT_CONFIG_FILE: read by cpack once per generator.
if(CPACK_GENERATOR STREQUAL "DEB")
  # Each package's description (CPACK_DEBIAN_<GROUP>_DESCRIPTION) starts with its own summary
  # line; without this CPack would put the project's one summary in front of both.
  unset(CPACK_PACKAGE_DESCRIPTION_SUMMARY)
endif()
