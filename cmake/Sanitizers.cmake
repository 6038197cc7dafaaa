# Instrumented builds (docs/fuzzing.md). Both flag sets apply to every target defined after this
# file is included, the libraries included, so that a report points into our code.
#   HYBRIDMAP_SANITIZE  ASan + UBSan (gcc or clang): make sanitize runs the unit and stage tests.
#   HYBRIDMAP_FUZZ      ASan + UBSan + libFuzzer coverage (clang only): tests/fuzz/ builds one
#                       <name>_fuzz executable per parser; make fuzz runs them.
option(HYBRIDMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HYBRIDMAP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)

if(HYBRIDMAP_SANITIZE OR HYBRIDMAP_FUZZ)
  # Every UB report aborts (a test or a fuzzer run fails), -g1 gives file:line in the reports.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # g++ 12's flow analysis of instrumented code reports maybe-uninitialized in libstdc++'s
    # <regex> (std::function in _NFA); not a finding of ours, and it fails -Werror builds.
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
if(HYBRIDMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HYBRIDMAP_FUZZ needs clang (CXX=clang++ CC=clang); found "
                        "${CMAKE_CXX_COMPILER_ID}")
  endif()
  # -Wno-unknown-warning-option: hm_warnings is tuned for g++ (-Wshadow=local).
  add_compile_options(-fsanitize=fuzzer-no-link -Wno-unknown-warning-option)
endif()
