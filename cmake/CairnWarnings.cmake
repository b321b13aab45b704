# Warnings and sanitizers applied to every cairn target through cairn_target_defaults().
add_library(cairn_compile_options INTERFACE)
target_compile_options(cairn_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough)
if(CAIRN_WERROR)
  target_compile_options(cairn_compile_options INTERFACE -Werror)
endif()
if(CAIRN_SANITIZE)
  target_compile_options(cairn_compile_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(cairn_compile_options INTERFACE -fsanitize=address,undefined)
endif()

if(CAIRN_FUZZ)
  # Coverage instrumentation for every library; the fuzz executables add the libFuzzer driver.
  target_compile_options(cairn_compile_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

function(cairn_target_defaults target)
  target_link_libraries(${target} PRIVATE cairn_compile_options)
endfunction()
