# Naming-rule gate (CONTRIBUTING.md): the modules already brought to the rule stay at zero
# violations. Runs tools/check-naming.sh on the module's translation units with clang-tidy 14
# (compile_commands.json of this build tree); skipped (exit 77) where clang-tidy is not installed.
# Label `naming`; `ctest -L naming` runs only these, `ctest -LE naming` leaves them out.
if(NOT CMAKE_EXPORT_COMPILE_COMMANDS)
  return()
endif()
foreach(_module IN ITEMS constitutive dem)
  if(TARGET lode_${_module})
    add_test(NAME naming.${_module}
      COMMAND sh "${PROJECT_SOURCE_DIR}/tools/check-naming.sh" "${PROJECT_BINARY_DIR}"
              -v -m ${_module} --strict)
    set_tests_properties(naming.${_module} PROPERTIES
      LABELS naming SKIP_RETURN_CODE 77 TIMEOUT 1500)
  endif()
endforeach()
