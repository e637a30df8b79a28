# Code version recorded in every output: the project version plus `git describe` when the
# source tree is a git checkout, with "-dirty" when a tracked file outside data/ and docs/ has
# uncommitted changes (a sweep writing its dataset into data/ does not make the code dirty).
#
# Used two ways: included at configure time (sets LODE_VERSION_STRING for messages), and run as
# a script at every build (`cmake -P`, target lode_version_file) to regenerate version.cpp, so
# an incremental build after new commits does not keep reporting the hash of the last
# configure. configure_file rewrites the file only when the text changes, so nothing is
# recompiled when the version is the same.
#   script mode: -DLODE_VERSION_IN=<template> -DLODE_VERSION_OUT=<file>
#                -DLODE_PROJECT_VERSION=<x.y.z> -DLODE_SOURCE_DIR=<dir> [-DGIT_EXECUTABLE=<git>]
if(NOT CMAKE_SCRIPT_MODE_FILE)
  set(LODE_PROJECT_VERSION "${PROJECT_VERSION}")
  set(LODE_SOURCE_DIR "${PROJECT_SOURCE_DIR}")
  find_package(Git QUIET)
endif()
set(LODE_GIT_DESCRIBE "")
if(GIT_EXECUTABLE AND EXISTS "${LODE_SOURCE_DIR}/.git")
  execute_process(
    COMMAND "${GIT_EXECUTABLE}" describe --always --abbrev=12
    WORKING_DIRECTORY "${LODE_SOURCE_DIR}"
    OUTPUT_VARIABLE LODE_GIT_DESCRIBE
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  execute_process(
    COMMAND "${GIT_EXECUTABLE}" status --porcelain --untracked-files=no -- .
            ":(exclude)data" ":(exclude)docs"
    WORKING_DIRECTORY "${LODE_SOURCE_DIR}"
    OUTPUT_VARIABLE _lode_git_changes
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  if(LODE_GIT_DESCRIBE AND _lode_git_changes)
    string(APPEND LODE_GIT_DESCRIBE "-dirty")
  endif()
endif()
if(LODE_GIT_DESCRIBE)
  set(LODE_VERSION_STRING "${LODE_PROJECT_VERSION}+g${LODE_GIT_DESCRIBE}")
else()
  set(LODE_VERSION_STRING "${LODE_PROJECT_VERSION}")
endif()
if(CMAKE_SCRIPT_MODE_FILE)
  configure_file("${LODE_VERSION_IN}" "${LODE_VERSION_OUT}" @ONLY)
else()
  message(STATUS "lode version: ${LODE_VERSION_STRING}")
endif()
