# GoogleTest suites, one executable per tests/<module>/test_*.cpp, registered with ctest.
# Special tests (C and Fortran ABI tests, the outside-consumer project, end-to-end tool
# runs) live in a CMakeLists.txt of their own folder, included when present.
find_package(GTest REQUIRED)
include(GoogleTest)

# lode_add_gtest_dir(<folder> <label> <libs...>): every test_*.cpp in the folder becomes
# an executable <label>_<file stem> linked with the libs, with its tests discovered.
function(lode_add_gtest_dir folder label)
  file(GLOB _tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp")
  foreach(_src IN LISTS _tests)
    get_filename_component(_stem "${_src}" NAME_WE)
    if(_stem IN_LIST LODE_GTEST_SKIP_${label})
      continue()
    endif()
    set(_exe "${label}_${_stem}")
    add_executable(${_exe} "${_src}")
    target_include_directories(${_exe} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/support")
    target_link_libraries(${_exe} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${_exe} PRIVATE
      LODE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      LODE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
      LODE_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
      $<$<TARGET_EXISTS:lode>:LODE_EXECUTABLE="$<TARGET_FILE:lode>">
      # which `lode` subcommands this build has (tools/CMakeLists.txt)
      $<$<TARGET_EXISTS:lode_dem>:LODE_TEST_HAVE_DEM=1>
      $<$<TARGET_EXISTS:lode_sweep>:LODE_TEST_HAVE_SWEEP=1>)
    lode_set_warnings(${_exe})
    if(TARGET lode)
      add_dependencies(${_exe} lode)
    endif()
    gtest_discover_tests(${_exe} TEST_PREFIX "${label}." PROPERTIES LABELS ${label} ENVIRONMENT OMP_WAIT_POLICY=passive DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

lode_add_gtest_dir(constitutive constitutive lode::constitutive)
if(TARGET lode_dem)
  lode_add_gtest_dir(dem dem lode::dem)
endif()
if(TARGET lode_calibration)
  find_package(Ceres 2 REQUIRED)
  lode_add_gtest_dir(calibration calibration lode::calibration Ceres::ceres nlohmann_json::nlohmann_json)
endif()
if(TARGET lode_sweep)
  lode_add_gtest_dir(sweep sweep lode::sweep nlohmann_json::nlohmann_json)
endif()
if(TARGET lode_scene)
  lode_add_gtest_dir(scene scene lode::scene nlohmann_json::nlohmann_json)
endif()
if(TARGET lode)
  # Tests of commands that this build leaves out (tools/CMakeLists.txt).
  set(LODE_GTEST_SKIP_tools "")
  if(NOT TARGET lode_dem)
    list(APPEND LODE_GTEST_SKIP_tools test_dem_bench)
  endif()
  if(NOT TARGET lode_sweep)
    list(APPEND LODE_GTEST_SKIP_tools test_sweep test_lammps)
  endif()
  lode_add_gtest_dir(tools tools lode::constitutive nlohmann_json::nlohmann_json)
endif()

foreach(_sub IN ITEMS capi umat consumer python calculix fuzz naming)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_sub}/CMakeLists.txt")
    add_subdirectory(${_sub})
  endif()
endforeach()
