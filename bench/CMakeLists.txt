# Benchmarks (Google Benchmark kernels) and the LAMMPS side-by-side scripts. Not tests:
# run them on purpose and record the numbers in docs/.
find_package(benchmark REQUIRED)
file(GLOB LODE_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(_src IN LISTS LODE_BENCH_SOURCES)
  get_filename_component(_stem "${_src}" NAME_WE)
  add_executable(${_stem} "${_src}")
  target_link_libraries(${_stem} PRIVATE lode::constitutive benchmark::benchmark)
  if(TARGET lode_dem)
    target_link_libraries(${_stem} PRIVATE lode::dem)
  endif()
  target_compile_options(${_stem} PRIVATE -O3)
  lode_set_warnings(${_stem})
endforeach()
