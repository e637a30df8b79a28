# pytest suites of the Python module (label python), one ctest per tests/python/test_*.py and
# one for the worked example docs/examples/python_tour.py. Without the module (no pybind11 or
# Python headers) or without pytest, one test says so and counts as skipped (exit 77).
set(_why "")
if(NOT LODE_PYTHON_MODULE_BUILT)
  set(_why "the Python module was not built (needs pybind11-dev and python3-dev: tools/setup-deps.sh)")
else()
  execute_process(COMMAND "${LODE_PYTHON_EXECUTABLE}" -c "import pytest"
                  RESULT_VARIABLE _no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_no_pytest)
    set(_why "pytest is not installed for ${LODE_PYTHON_EXECUTABLE} (apt-get install python3-pytest)")
  endif()
endif()
if(_why)
  message(STATUS "python tests: skipped: ${_why}")
  add_test(NAME python.skipped COMMAND "${CMAKE_COMMAND}" -E echo "skipped: ${_why}")
  set_tests_properties(python.skipped PROPERTIES LABELS python SKIP_REGULAR_EXPRESSION "skipped:")
  return()
endif()

set(_env
  "PYTHONPATH=${LODE_PYTHON_PACKAGE_DIR}"
  "LODE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "PYTHONDONTWRITEBYTECODE=1"
  "OMP_WAIT_POLICY=passive")
if(TARGET lode)
  list(APPEND _env "LODE_EXECUTABLE=$<TARGET_FILE:lode>")
endif()
# Suites that need the DEM engine (lode.dem, `lode dem run`): in a build without it
# (-DLODE_BUILD_DEM=OFF) each is one test that says so and counts as skipped.
set(_needs_dem dem dumps tour)
set(_no_dem_why "the DEM engine is not built (-DLODE_BUILD_DEM=OFF), so lode.dem and `lode dem` are missing")
function(_lode_python_skip name why)
  add_test(NAME python.${name} COMMAND "${CMAKE_COMMAND}" -E echo "skipped: ${why}")
  set_tests_properties(python.${name} PROPERTIES LABELS python SKIP_REGULAR_EXPRESSION "skipped:")
endfunction()
file(GLOB _suites CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.py")
foreach(_suite IN LISTS _suites)
  get_filename_component(_stem "${_suite}" NAME_WE)
  string(REPLACE "test_" "" _name "${_stem}")
  if(_name IN_LIST _needs_dem AND NOT TARGET lode_dem)
    _lode_python_skip(${_name} "${_no_dem_why}")
    continue()
  endif()
  add_test(NAME python.${_name}
           COMMAND "${LODE_PYTHON_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                   --rootdir "${CMAKE_CURRENT_SOURCE_DIR}" "${_suite}"
           WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  set_tests_properties(python.${_name} PROPERTIES LABELS python ENVIRONMENT "${_env}")
endforeach()
if(NOT TARGET lode_dem)
  _lode_python_skip(tour "${_no_dem_why}")
  return()
endif()
add_test(NAME python.tour
         COMMAND "${LODE_PYTHON_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/docs/examples/python_tour.py"
                 --out-dir "${CMAKE_CURRENT_BINARY_DIR}/tour"
         WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(python.tour PROPERTIES LABELS python ENVIRONMENT "${_env}")
