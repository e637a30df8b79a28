# lode::calibration — dataset I/O and validation, Ceres residuals, NLopt starts, fits,
# reports, model selection, and (src/figures) the figures and the Markdown report of
# `lode plot` / `lode report`. Depends on lode::constitutive (never on dem).
find_package(Ceres 2 REQUIRED)
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Boost.Math (header-only): quantiles of the chi-squared distribution for the fit diagnostics.
find_package(Boost 1.74 REQUIRED)

file(GLOB LODE_CALIBRATION_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp"
  "${CMAKE_CURRENT_SOURCE_DIR}/src/figures/*.cpp")
add_library(lode_calibration ${LODE_CALIBRATION_SOURCES})
add_library(lode::calibration ALIAS lode_calibration)
set_target_properties(lode_calibration PROPERTIES EXPORT_NAME calibration OUTPUT_NAME lode_calibration LINKER_LANGUAGE CXX)
target_include_directories(lode_calibration PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lode_calibration
  PUBLIC lode::constitutive
  PRIVATE Ceres::ceres NLopt::nlopt $<BUILD_INTERFACE:Boost::headers> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# The renderer tools/plot.py in the source tree, the plotter's last resort (figures/plotter.hpp);
# set on that one file so that the rest of the library compiles the same from any checkout.
set_source_files_properties("${CMAKE_CURRENT_SOURCE_DIR}/src/figures/plotter.cpp" PROPERTIES
  COMPILE_DEFINITIONS "LODE_SOURCE_PLOT_SCRIPT=\"${PROJECT_SOURCE_DIR}/tools/plot.py\"")
lode_set_warnings(lode_calibration)
lode_install_target(lode_calibration)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
