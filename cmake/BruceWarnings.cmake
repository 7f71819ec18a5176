# Warnings for project targets only (never applied to third-party headers, which are SYSTEM includes).
function(bruce_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
    -Wformat=2 -Wimplicit-fallthrough)
  if(BRUCE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(BRUCE_SANITIZE)
    # GCC 12 reports false -Wmaybe-uninitialized inside libstdc++ (std::regex, std::function)
    # when instrumenting with -fsanitize=address: keep the warning, not as an error.
    target_compile_options(${target} PRIVATE -Wno-error=maybe-uninitialized)
  endif()
endfunction()

# Debian's Simbody 3.7 is built without NDEBUG and its State layout depends on it
# (docs/theory.md section 7): every translation unit that includes Simbody headers
# must be compiled without NDEBUG, in every build type.
function(bruce_simbody_flags target)
  target_compile_options(${target} PRIVATE -UNDEBUG)
endfunction()
