# Naming-rule gate (CONTRIBUTING.md): the modules already brought to the rule stay at zero
# violations. Runs tools/check-naming.sh on the module's translation units with clang-tidy 14
# (compile_commands.json of this build tree); skipped (exit 77) where clang-tidy is not installed.
# Label `naming`; `ctest -L naming` runs only these, `ctest -LE naming` leaves them out.
if(NOT CMAKE_EXPORT_COMPILE_COMMANDS)
  return()
endif()
# The modules at zero whose translation units this build has: a module's library target, for
# tests (this directory is part of it) always, and for bench (added after tests/) the option
# that builds it.
set(_naming_modules)
foreach(_entry IN ITEMS constitutive:lode_constitutive dem:lode_dem calibration:lode_calibration
                       sweep:lode_sweep scene:lode_scene tools:lode python:lode_python)
  string(REPLACE ":" ";" _entry "${_entry}")
  list(GET _entry 0 _module)
  list(GET _entry 1 _target)
  if(TARGET ${_target})
    list(APPEND _naming_modules ${_module})
  endif()
endforeach()
list(APPEND _naming_modules tests)
if(LODE_BUILD_BENCH)
  list(APPEND _naming_modules bench)
endif()
foreach(_module IN LISTS _naming_modules)
  add_test(NAME naming.${_module}
    COMMAND sh "${PROJECT_SOURCE_DIR}/tools/check-naming.sh" "${PROJECT_BINARY_DIR}"
            -v -m ${_module} --strict)
  set_tests_properties(naming.${_module} PROPERTIES
    LABELS naming SKIP_RETURN_CODE 77 TIMEOUT 1500)
endforeach()
