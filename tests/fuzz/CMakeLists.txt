# Parsers of outside data under fuzzing (docs/fuzzing.md). One hm_fuzzer() line per target:
#   hm_fuzzer(<name> <libraries>...)  builds <name>_fuzz.cpp; its seeds are corpus/<name>/.
# With HYBRIDMAP_FUZZ (clang): the libFuzzer executable <name>_fuzz, built by the target
# hm_fuzzers and run by `make fuzz` (tests/fuzz/run_fuzzers.sh). In every other build:
# <name>_replay, which feeds each file of corpus/<name>/ once through the same entry point, as
# the test FuzzCorpus.<name>, so that every input that once broke a parser stays fixed.
add_custom_target(hm_fuzzers)
function(hm_fuzzer name)
  if(HYBRIDMAP_FUZZ)
    set(exe ${name}_fuzz)
    add_executable(${exe} ${name}_fuzz.cpp fuzz_util.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    add_dependencies(hm_fuzzers ${exe})
  else()
    set(exe ${name}_replay)
    add_executable(${exe} ${name}_fuzz.cpp fuzz_util.cpp replay_main.cpp)
    add_test(NAME FuzzCorpus.${name} COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  target_link_libraries(${exe} PRIVATE ${ARGN} hm_warnings)
  target_compile_definitions(${exe} PRIVATE
    HM_FUZZ_SESSION_BASE="${CMAKE_CURRENT_SOURCE_DIR}/session_base")
endfunction()

hm_fuzzer(pcd hm_formats)
hm_fuzzer(ply hm_formats)
hm_fuzzer(ptx hm_formats)
hm_fuzzer(las hm_formats)
hm_fuzzer(image_header hm_formats)
hm_fuzzer(calibration hm_formats)
hm_fuzzer(tum hm_formats)
hm_fuzzer(session hm_stage_ingest)
hm_fuzzer(e57 hm_formats)
hm_fuzzer(laz hm_formats)
hm_fuzzer(ros1_bag hm_formats hm_formats_ros1)
