# Warnings for project code only (dependencies' headers are SYSTEM includes).
add_library(grug_warnings INTERFACE)
target_compile_options(grug_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:C,CXX>:-Wall -Wextra -Werror>
  $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>)

# Sanitizer builds are selected by GRUG_SANITIZE (set by the asan/ubsan presets).
set(GRUG_SANITIZE "" CACHE STRING "Sanitizers: '', address, undefined")
if(GRUG_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
elseif(GRUG_SANITIZE STREQUAL "undefined")
  add_compile_options(-fsanitize=undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=undefined)
elseif(NOT GRUG_SANITIZE STREQUAL "")
  message(FATAL_ERROR "GRUG_SANITIZE='${GRUG_SANITIZE}': expected '', address or undefined")
endif()
# The installed libraries (cmake/GrugInstall.cmake) link it as $<BUILD_INTERFACE:grug_warnings>,
# so the exported targets neither pass these flags on nor name this target.
