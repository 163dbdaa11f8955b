# Project-wide compile flags, applied through one interface target that every
# fivebar target links, so third-party headers (included as SYSTEM) stay quiet.
add_library(fivebar_flags INTERFACE)
target_compile_options(fivebar_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wnull-dereference -Wdouble-promotion -Wimplicit-fallthrough)
if(FIVEBAR_WARNINGS_AS_ERRORS)
  target_compile_options(fivebar_flags INTERFACE -Werror)
endif()
if(FIVEBAR_SANITIZE)
  set(_fivebar_san -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(fivebar_flags INTERFACE ${_fivebar_san})
  target_link_options(fivebar_flags INTERFACE ${_fivebar_san})
endif()
