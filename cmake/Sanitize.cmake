# Instrumented configurations (each in its own build folder, both off by default):
#   RECEDE_SANITIZE=address,undefined  every target built with these sanitizers (gcc or clang),
#                                      for the unit and bad-input tests (scripts/sanitize.sh).
#   RECEDE_FUZZ=ON                     clang only: libraries with -fsanitize=fuzzer-no-link plus
#                                      ASan/UBSan, the fuzz/ targets linked with libFuzzer
#                                      (scripts/fuzz.sh).
# UBSan stops at the first report (-fno-sanitize-recover), so a finding fails the run.
set(RECEDE_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (empty: none)")
option(RECEDE_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments every library)" OFF)

if(RECEDE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RECEDE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ "
                        "-DCMAKE_C_COMPILER=clang")
  endif()
  if(NOT RECEDE_SANITIZE)
    set(RECEDE_SANITIZE "address,undefined")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(RECEDE_SANITIZE)
  add_compile_options(-fsanitize=${RECEDE_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${RECEDE_SANITIZE})
  message(STATUS "recede: sanitizers ${RECEDE_SANITIZE} (${CMAKE_CXX_COMPILER_ID})")
endif()
