# Fuzz harnesses (fuzz/README section in the top-level README.md).
#
# Always: fuzz_NAME_replay, each harness linked with replay.c, and the ctest
# tests fuzz_regressions_NAME that feed it fuzz/regressions/NAME (every crash
# ever found) and fuzz/corpus/NAME (the seeds).
# With -DSOMAC_FUZZ=ON and clang (scripts/fuzz.sh does this): fuzz_NAME, the
# libFuzzer binaries, with the library instrumented for coverage, ASan, UBSan.
set(SOMAC_FUZZ_HARNESSES
  quantity design_load design_set axis csv measure pixels cameras catalog)
option(SOMAC_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)

add_library(somac_fuzz_replay OBJECT fuzz_util.c replay.c)
foreach(h ${SOMAC_FUZZ_HARNESSES})
  add_executable(fuzz_${h}_replay fuzz_${h}.c $<TARGET_OBJECTS:somac_fuzz_replay>)
  target_link_libraries(fuzz_${h}_replay PRIVATE somac_static)
  if(SOMAC_TESTS)
    add_test(NAME fuzz_regressions_${h}
             COMMAND fuzz_${h}_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h}
                                      ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h})
  endif()
endforeach()

if(SOMAC_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SOMAC_FUZZ needs clang (cmake -DCMAKE_C_COMPILER=clang)")
  endif()
  set(fuzz_san -fsanitize=address,undefined -fno-sanitize-recover=undefined
               -fno-omit-frame-pointer -g)
  # coverage in the library, so libFuzzer sees inside the parsers
  target_compile_options(somac_obj PRIVATE -fsanitize=fuzzer-no-link ${fuzz_san})
  # so every program on the instrumented library links the sanitizer runtimes
  target_link_options(somac_static INTERFACE -fsanitize=fuzzer-no-link ${fuzz_san})
  target_link_options(somac_shared PRIVATE -fsanitize=fuzzer-no-link ${fuzz_san})
  foreach(h ${SOMAC_FUZZ_HARNESSES})
    add_executable(fuzz_${h} fuzz_${h}.c fuzz_util.c)
    target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer ${fuzz_san})
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer ${fuzz_san})
    target_link_libraries(fuzz_${h} PRIVATE somac_static)
  endforeach()
endif()
