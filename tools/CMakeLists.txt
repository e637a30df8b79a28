# The `lode` command: the only place where the modules meet. Each subcommand lives in
# tools/src/cmd_<name>.cpp and registers itself with LODE_REGISTER_COMMAND (command.hpp),
# so subcommands are added without touching main.cpp.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB LODE_TOOL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_executable(lode ${LODE_TOOL_SOURCES})
target_include_directories(lode PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(lode PRIVATE lode::constitutive CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET lode_dem)
  target_link_libraries(lode PRIVATE lode::dem)
  target_compile_definitions(lode PRIVATE LODE_HAVE_DEM=1)
endif()
if(TARGET lode_calibration)
  target_link_libraries(lode PRIVATE lode::calibration)
  target_compile_definitions(lode PRIVATE LODE_HAVE_CALIBRATION=1)
endif()
lode_set_warnings(lode)
install(TARGETS lode RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# MPI for `lode sweep --mpi` (ranks share the grid; rank 0 writes the dataset). Without
# Open MPI the option is still parsed and says that this build lacks it.
if(LODE_ENABLE_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    target_link_libraries(lode PRIVATE MPI::MPI_CXX)
    target_compile_definitions(lode PRIVATE LODE_HAVE_MPI=1)
  endif()
endif()
install(PROGRAMS plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/lode)
