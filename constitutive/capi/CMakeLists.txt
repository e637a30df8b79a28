# lode::capi — the C ABI (lode/lode.h) as a shared library. Links the constitutive core only.
# Hidden visibility: only the lode_* functions of the header are exported; the static
# lode_constitutive linked into it stays private (--exclude-libs), so a host that also links
# lode::umat or its own copy of Eigen code sees no clashing symbols.
add_library(lode_capi SHARED src/lode_capi.cpp)
add_library(lode::capi ALIAS lode_capi)
set_target_properties(lode_capi PROPERTIES
  EXPORT_NAME capi
  OUTPUT_NAME lode_capi
  VERSION ${PROJECT_VERSION}
  SOVERSION 1
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(lode_capi
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(lode_capi PRIVATE lode::constitutive)
# A version script hides even the C++ standard library's template instances.
target_link_options(lode_capi PRIVATE "LINKER:--exclude-libs,ALL"
                    "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/lode_capi.map")
set_property(TARGET lode_capi APPEND PROPERTY LINK_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/lode_capi.map")
if(NOT LODE_SANITIZE)
  # Every symbol resolved at link time (sanitizer runtimes are resolved at load time instead).
  target_link_options(lode_capi PRIVATE "LINKER:--no-undefined")
endif()
lode_set_warnings(lode_capi)
lode_install_target(lode_capi)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
