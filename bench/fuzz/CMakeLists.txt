# Fuzzing harness of lode's readers (docs/reliability.md "Fuzzing"): one libFuzzer executable per
# target of fuzz_targets.cpp, built with Debian's clang-14 (tools/setup-fuzz-deps.sh) as a
# project of its own, from the reader sources only (no OpenMP, Ceres or MPI needed):
#   CC=clang-14 CXX=clang++-14 cmake -S bench/fuzz -B build/fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build/fuzz -j2
# bench/fuzz/run.sh builds and runs every target. The kept corpus runs in ctest with the normal
# build (tests/fuzz).
cmake_minimum_required(VERSION 3.25)
project(lode_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "bench/fuzz needs clang (libFuzzer): CXX=clang++-14")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_path(LODE_XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
get_filename_component(LODE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

set(LODE_VERSION_STRING "fuzz")
configure_file("${LODE_ROOT}/constitutive/src/version.cpp.in"
               "${CMAKE_CURRENT_BINARY_DIR}/version.cpp" @ONLY)
file(GLOB _constitutive CONFIGURE_DEPENDS "${LODE_ROOT}/constitutive/src/*.cpp")
# The sweep config reader checks every point's run options, so the whole DEM library comes along.
file(GLOB _dem CONFIGURE_DEPENDS "${LODE_ROOT}/dem/src/*.cpp")
set(_readers
    ${_constitutive} "${CMAKE_CURRENT_BINARY_DIR}/version.cpp" ${_dem}
    "${LODE_ROOT}/calibration/src/dataset.cpp" "${LODE_ROOT}/calibration/src/dataset_columns.cpp"
    "${LODE_ROOT}/sweep/src/config.cpp" "${LODE_ROOT}/sweep/src/override.cpp"
    "${LODE_ROOT}/sweep/src/lammps_log.cpp" "${LODE_ROOT}/sweep/src/cost.cpp"
    "${LODE_ROOT}/sweep/src/continuation.cpp"
    "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_targets.cpp")
set(_sanitizers "address,undefined")
add_library(lode_fuzz_readers STATIC ${_readers})
target_include_directories(lode_fuzz_readers PUBLIC
  "${LODE_ROOT}/constitutive/include" "${LODE_ROOT}/dem/include"
  "${LODE_ROOT}/calibration/include" "${LODE_ROOT}/sweep/include")
target_link_libraries(lode_fuzz_readers PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                                               OpenMP::OpenMP_CXX)
target_compile_options(lode_fuzz_readers PUBLIC
  -fsanitize=${_sanitizers},fuzzer-no-link -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The material-point driver includes the linking kit's internal header, as in constitutive/.
set_source_files_properties("${LODE_ROOT}/constitutive/src/material_point_driver.cpp" PROPERTIES
  INCLUDE_DIRECTORIES "${LODE_ROOT}/constitutive/capi/src")

# The blocked envelope kernels are linked but never run by a reader: compiled plainly (with
# sanitizers and optimisation clang takes over an hour on this file).
set_source_files_properties("${LODE_ROOT}/constitutive/src/block_kernels.cpp" PROPERTIES
  COMPILE_OPTIONS "-O0;-fno-sanitize=all")

foreach(_target IN ITEMS dataset_csv sidecar model_file lammps_data checkpoint sweep_config
                         lammps_log)
  add_executable(fuzz_${_target} fuzz_main.cpp)
  target_compile_definitions(fuzz_${_target} PRIVATE LODE_FUZZ_TARGET="${_target}")
  target_link_libraries(fuzz_${_target} PRIVATE lode_fuzz_readers)
  target_link_options(fuzz_${_target} PRIVATE -fsanitize=${_sanitizers},fuzzer)
endforeach()
