# Naming-rule gate (CONTRIBUTING.md): the modules already brought to the rule stay at zero
# violations. Runs tools/check-naming.sh on the module's translation units with clang-tidy 14
# (compile_commands.json of this build tree); skipped (exit 77) where clang-tidy is not installed.
# Label `naming`; `ctest -L naming` runs only these, `ctest -LE naming` leaves them out.
if(NOT CMAKE_EXPORT_COMPILE_COMMANDS)
  return()
endif()
# MODULE:TARGET, the target that exists when the module is built.
foreach(_entry IN ITEMS constitutive:lode_constitutive dem:lode_dem calibration:lode_calibration
                       tools:lode)
  string(REPLACE ":" ";" _entry "${_entry}")
  list(GET _entry 0 _module)
  list(GET _entry 1 _target)
  if(TARGET ${_target})
    add_test(NAME naming.${_module}
      COMMAND sh "${PROJECT_SOURCE_DIR}/tools/check-naming.sh" "${PROJECT_BINARY_DIR}"
              -v -m ${_module} --strict)
    set_tests_properties(naming.${_module} PROPERTIES
      LABELS naming SKIP_RETURN_CODE 77 TIMEOUT 1500)
  endif()
endforeach()
