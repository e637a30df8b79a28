# Outside-consumer test: install this build tree into a scratch prefix, then configure, build
# and run a separate CMake project (project/) that does find_package(lode CONFIG REQUIRED ...)
# and links lode::constitutive and lode::capi, exactly as an FEM/MPM code would.
# It installs the whole tree, so it expects a complete build (ctest after `cmake --build`).
set(_lode_consumer_work "${CMAKE_CURRENT_BINARY_DIR}/work")
add_test(NAME consumer.find_package
  COMMAND "${CMAKE_COMMAND}"
    -DLODE_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DLODE_CONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/project
    -DLODE_CONSUMER_WORK=${_lode_consumer_work}
    -DLODE_MODEL_FILE=${PROJECT_SOURCE_DIR}/tests/capi/model_ww.json
    -DLODE_GENERATOR=${CMAKE_GENERATOR}
    -DLODE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DLODE_C_COMPILER=${CMAKE_C_COMPILER}
    -DLODE_CONFIG=$<CONFIG>
    -P "${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake")
set_tests_properties(consumer.find_package PROPERTIES LABELS consumer TIMEOUT 600)
