# Benchmarks (Google Benchmark kernels) and the LAMMPS side-by-side scripts. Not tests:
# run them on purpose and record the numbers in docs/.
find_package(benchmark REQUIRED)
file(GLOB LODE_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(_src IN LISTS LODE_BENCH_SOURCES)
  get_filename_component(_stem "${_src}" NAME_WE)
  # bench_calibration needs the calibrator (Ceres/NLopt), bench_dem the DEM; skip each when
  # its module is not built.
  if(_stem STREQUAL "bench_calibration" AND NOT TARGET lode_calibration)
    continue()
  endif()
  if(_stem STREQUAL "bench_dem" AND NOT TARGET lode_dem)
    continue()
  endif()
  add_executable(${_stem} "${_src}")
  target_link_libraries(${_stem} PRIVATE lode::constitutive benchmark::benchmark)
  if(TARGET lode_dem)
    target_link_libraries(${_stem} PRIVATE lode::dem)
  endif()
  if(_stem STREQUAL "bench_calibration")
    target_link_libraries(${_stem} PRIVATE lode::calibration)
  endif()
  if(_stem STREQUAL "bench_kernel_stages")  # times the library's internal kernels
    target_include_directories(${_stem} PRIVATE "${PROJECT_SOURCE_DIR}/constitutive/src")
  endif()
  target_compile_options(${_stem} PRIVATE -O3)
  lode_set_warnings(${_stem})
endforeach()

# The C ABI from C (one n-point call against n one-point calls), when the ABI is built.
if(TARGET lode_capi)
  add_executable(bench_capi_speed capi_speed.c)
  set_target_properties(bench_capi_speed PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
  target_link_libraries(bench_capi_speed PRIVATE lode::capi)
  target_compile_options(bench_capi_speed PRIVATE -O2)
  lode_set_warnings(bench_capi_speed)
endif()
