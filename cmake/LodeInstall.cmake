# Installable package: `cmake --install` gives headers, libraries and a package config so
# that an outside project does find_package(lode CONFIG REQUIRED) and links lode::<module>.
# Modules register their installable targets with lode_install_target().
include(CMakePackageConfigHelpers)

get_property(_lode_targets GLOBAL PROPERTY LODE_INSTALL_TARGETS)
if(_lode_targets)
  install(TARGETS ${_lode_targets}
    EXPORT lodeTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT lodeTargets
    NAMESPACE lode::
    FILE lodeTargets.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lode)
endif()

configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/lodeConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/lodeConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lode)
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/lodeConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES
  "${PROJECT_BINARY_DIR}/lodeConfig.cmake"
  "${PROJECT_BINARY_DIR}/lodeConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lode)
