# lode_set_warnings(<target>): the house warning set; -Werror when LODE_WERROR is on (CI).
function(lode_set_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>
    $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -Wpedantic>)
  if(LODE_WERROR)
    target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX,C>:-Werror>)
  endif()
endfunction()

# lode_install_target(<target>): add a library to the exported, installable set.
function(lode_install_target target)
  set_property(GLOBAL APPEND PROPERTY LODE_INSTALL_TARGETS ${target})
endfunction()
