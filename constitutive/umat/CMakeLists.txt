# lode::umat — Abaqus/Standard-style `umat_` and Abaqus/Explicit-style `vumat_` entry points in
# their own shared library (liblode_umat.so), for Abaqus, MOOSE's AbaqusUMATStress and any host
# that dlopens a UMAT or VUMAT. It links the constitutive core only — never Ceres or NLopt
# (checked by the umat.link_interface test) — and exports nothing but umat_ and vumat_.
add_library(lode_umat SHARED src/umat.cpp src/vumat.cpp src/abaqus_common.cpp)
add_library(lode::umat ALIAS lode_umat)
set_target_properties(lode_umat PROPERTIES
  EXPORT_NAME umat
  OUTPUT_NAME lode_umat
  VERSION ${PROJECT_VERSION}
  SOVERSION 1
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(lode_umat PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../capi/src")
target_link_libraries(lode_umat PRIVATE lode::constitutive)
# A version script hides even the C++ standard library's template instances.
target_link_options(lode_umat PRIVATE "LINKER:--exclude-libs,ALL"
                    "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/lode_umat.map")
set_property(TARGET lode_umat APPEND PROPERTY LINK_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/lode_umat.map")
if(NOT LODE_SANITIZE)
  # Every symbol resolved at link time (sanitizer runtimes are resolved at load time instead).
  target_link_options(lode_umat PRIVATE "LINKER:--no-undefined")
endif()
lode_set_warnings(lode_umat)
lode_install_target(lode_umat)
