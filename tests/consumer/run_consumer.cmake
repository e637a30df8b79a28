# Script mode (cmake -P): install -> configure -> build -> run the outside project.
# Each stage stops the test with the stage name and the tool's output on failure.
foreach(_v LODE_BUILD_DIR LODE_CONSUMER_SOURCE LODE_CONSUMER_WORK LODE_MODEL_FILE LODE_GENERATOR)
  if(NOT DEFINED ${_v})
    message(FATAL_ERROR "run_consumer.cmake: -D${_v}=... is required")
  endif()
endforeach()
if(NOT LODE_CONFIG)
  set(LODE_CONFIG Release)
endif()

set(_prefix "${LODE_CONSUMER_WORK}/prefix")
set(_build "${LODE_CONSUMER_WORK}/build")
file(REMOVE_RECURSE "${LODE_CONSUMER_WORK}")
file(MAKE_DIRECTORY "${LODE_CONSUMER_WORK}")

function(lode_consumer_stage name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "consumer stage '${name}' failed (${_rc}):\n${_out}\n${_err}")
  endif()
  message(STATUS "consumer stage '${name}': ok")
  set(LODE_STAGE_OUTPUT "${_out}" PARENT_SCOPE)
endfunction()

lode_consumer_stage(install
  "${CMAKE_COMMAND}" --install "${LODE_BUILD_DIR}" --prefix "${_prefix}" --config ${LODE_CONFIG})

# The installed tree must be self-contained: the package config and the C header are there.
foreach(_f lib/cmake/lode/lodeConfig.cmake lib/cmake/lode/lodeTargets.cmake include/lode/lode.h
           include/lode/constitutive/version.hpp)
  if(NOT EXISTS "${_prefix}/${_f}")
    # GNUInstallDirs may pick lib64 on some hosts.
    string(REPLACE "lib/" "lib64/" _f64 "${_f}")
    if(NOT EXISTS "${_prefix}/${_f64}")
      message(FATAL_ERROR "installed tree lacks ${_f}")
    endif()
  endif()
endforeach()

set(_compilers "")
if(LODE_CXX_COMPILER)
  list(APPEND _compilers "-DCMAKE_CXX_COMPILER=${LODE_CXX_COMPILER}")
endif()
if(LODE_C_COMPILER)
  list(APPEND _compilers "-DCMAKE_C_COMPILER=${LODE_C_COMPILER}")
endif()
# Ask for every component the tree was built with (a build without DEM or calibration, as
# the sanitizer preset makes, still checks the constitutive path).
set(_all OFF)
file(GLOB _dem_libs "${_prefix}/lib*/liblode_dem.*")
file(GLOB _cal_libs "${_prefix}/lib*/liblode_calibration.*")
if(_dem_libs AND _cal_libs)
  set(_all ON)
endif()
lode_consumer_stage(configure
  "${CMAKE_COMMAND}" -S "${LODE_CONSUMER_SOURCE}" -B "${_build}" -G "${LODE_GENERATOR}"
  "-DCMAKE_BUILD_TYPE=${LODE_CONFIG}" "-DCMAKE_PREFIX_PATH=${_prefix}"
  "-DLODE_CONSUMER_ALL_COMPONENTS=${_all}" ${_compilers})
lode_consumer_stage(build "${CMAKE_COMMAND}" --build "${_build}" --config ${LODE_CONFIG})

# The executables run from the build tree of the consumer: they find the installed shared
# libraries through the RPATH CMake gives them, not through LD_LIBRARY_PATH.
lode_consumer_stage(run-cxx "${_build}/lode_consumer_cxx" "${LODE_MODEL_FILE}")
message(STATUS "${LODE_STAGE_OUTPUT}")
lode_consumer_stage(run-c "${_build}/lode_consumer_c" "${LODE_MODEL_FILE}")
message(STATUS "${LODE_STAGE_OUTPUT}")
if(_all)
  lode_consumer_stage(run-all "${_build}/lode_consumer_all")
  message(STATUS "${LODE_STAGE_OUTPUT}")
endif()
file(REMOVE_RECURSE "${LODE_CONSUMER_WORK}")
