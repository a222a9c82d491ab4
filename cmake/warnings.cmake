# Warnings apply to rtaccel's own targets only (not to third-party headers,
# which are included as SYSTEM by their imported targets).
function(rtaccel_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(RTACCEL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
