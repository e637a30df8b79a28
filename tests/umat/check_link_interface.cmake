# Script mode: the UMAT library must stay a thin adapter over the constitutive core.
#   * no dependency on the calibrator's or the DEM's libraries (Ceres, NLopt, glog, OpenMP);
#   * umat_ and vumat_ are the only exported symbols (hidden visibility, --exclude-libs, version
#     script).
foreach(_v LIBRARY OBJDUMP NM)
  if(NOT ${_v})
    message(FATAL_ERROR "check_link_interface.cmake: -D${_v}=... is required")
  endif()
endforeach()
execute_process(COMMAND "${OBJDUMP}" -p "${LIBRARY}" OUTPUT_VARIABLE _headers RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "objdump -p ${LIBRARY} failed")
endif()
string(REGEX MATCHALL "NEEDED[ \t]+[^\n]+" _needed "${_headers}")
message(STATUS "${LIBRARY}: ${_needed}")
foreach(_n IN LISTS _needed)
  if(_n MATCHES "ceres|nlopt|glog|gflags|gomp|omp|lode_calibration|lode_dem")
    message(FATAL_ERROR "liblode_umat must not depend on ${_n}")
  endif()
endforeach()
execute_process(COMMAND "${NM}" -D -C --defined-only "${LIBRARY}" OUTPUT_VARIABLE _symbols
                RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "nm -D ${LIBRARY} failed")
endif()
foreach(_entry umat_ vumat_)
  if(NOT _symbols MATCHES "[ \t]T[ \t]+${_entry}\n")
    message(FATAL_ERROR "${_entry} is not exported by ${LIBRARY}:\n${_symbols}")
  endif()
endforeach()
# Every other defined dynamic symbol is hidden by the version script (lode_umat.map); "A"
# lines are version-node definitions, not code.
string(REPLACE "\n" ";" _lines "${_symbols}")
foreach(_line IN LISTS _lines)
  if(_line MATCHES "^[0-9a-fA-F]* *[A-Za-z] +(.+)$")
    set(_name "${CMAKE_MATCH_1}")
    if(NOT _name STREQUAL "umat_" AND NOT _name STREQUAL "vumat_" AND
       NOT _line MATCHES "^[0-9a-fA-F]* +A ")
      message(FATAL_ERROR "${LIBRARY} exports more than umat_ and vumat_: ${_line}")
    endif()
  endif()
endforeach()
message(STATUS "ok: umat_ and vumat_ are the only exports, no calibration/DEM dependency")
