# lode's UMAT inside CalculiX (label calculix): a one-element triaxial compression and a block
# sheared between plates, each compared with `lode drive` (run_case.py). They need a ccx built
# with external user materials: tools/build-ccx-with-lode.sh makes build/ccx/ccx (Debian's
# /usr/bin/ccx is built without them). Otherwise one test says so and counts as skipped.
# -DLODE_CCX=path chooses one; else build/ccx/ccx (the script's), else ccx on PATH.
if(LODE_CCX)
  set(LODE_CCX_EXECUTABLE "${LODE_CCX}")
elseif(EXISTS "${PROJECT_SOURCE_DIR}/build/ccx/ccx")
  set(LODE_CCX_EXECUTABLE "${PROJECT_SOURCE_DIR}/build/ccx/ccx")
else()
  find_program(LODE_CCX_ON_PATH NAMES ccx)
  set(LODE_CCX_EXECUTABLE "${LODE_CCX_ON_PATH}")
endif()
find_program(LODE_CALCULIX_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(_why "")
if(NOT TARGET lode OR NOT TARGET lode_umat OR NOT LODE_CALCULIX_PYTHON)
  set(_why "needs the lode program, liblode_umat.so and python3")
elseif(NOT LODE_CCX_EXECUTABLE)
  set(_why "no ccx found (tools/build-ccx-with-lode.sh builds one)")
else()
  file(STRINGS "${LODE_CCX_EXECUTABLE}" _ext REGEX "invalid material name" LIMIT_COUNT 1)
  if(NOT _ext)
    set(_why "${LODE_CCX_EXECUTABLE} was built without external user materials (Debian's is); tools/build-ccx-with-lode.sh builds one that has them")
  endif()
endif()
if(_why)
  message(STATUS "calculix tests: skipped: ${_why}")
  add_test(NAME calculix.skipped COMMAND "${CMAKE_COMMAND}" -E echo "skipped: ${_why}")
  set_tests_properties(calculix.skipped PROPERTIES LABELS calculix SKIP_REGULAR_EXPRESSION "skipped:")
  return()
endif()
message(STATUS "calculix tests: ${LODE_CCX_EXECUTABLE}")
foreach(_case txc shear)
  add_test(NAME calculix.${_case}
           COMMAND "${LODE_CALCULIX_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/run_case.py"
                   --ccx "${LODE_CCX_EXECUTABLE}" --lode "$<TARGET_FILE:lode>"
                   --umat-lib "$<TARGET_FILE:lode_umat>"
                   --model-file "${PROJECT_SOURCE_DIR}/tests/capi/model_ww.json"
                   --case ${_case} --work-dir "${CMAKE_CURRENT_BINARY_DIR}/${_case}")
  set_tests_properties(calculix.${_case} PROPERTIES LABELS calculix SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
