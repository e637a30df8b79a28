# Code version recorded in every output: the project version plus `git describe` when the
# source tree is a git checkout (with "-dirty" for uncommitted changes).
set(LODE_GIT_DESCRIBE "")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  execute_process(
    COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --abbrev=12
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    OUTPUT_VARIABLE LODE_GIT_DESCRIBE
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
endif()
if(LODE_GIT_DESCRIBE)
  set(LODE_VERSION_STRING "${PROJECT_VERSION}+g${LODE_GIT_DESCRIBE}")
else()
  set(LODE_VERSION_STRING "${PROJECT_VERSION}")
endif()
message(STATUS "lode version: ${LODE_VERSION_STRING}")
