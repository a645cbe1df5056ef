# web/wasm.cmake -- the WebAssembly build of libsomac for the browser explorer
# (SOMAC_WASM=ON, configured with Emscripten's emcmake; scripts/build_web.sh).
#
# The same library sources as the native build, chosen here without editing
# them, minus what the browser does not need and cannot link without GSL:
#   - src/measure/ (measurement files, triangulation, registration,
#     calibration: GSL SVD and multifit);
#   - src/push/ (the frictional push: GSL eigenvalues), src/mc/ (the
#     tolerance study) and src/nav/ (navigation): not part of the page;
#   - src/solve/hybrid.c, GSL's hybridsj fallback after a failed Newton
#     solve: in the browser such a solve fails with SOMAC_ENOCONV and the
#     library's message (web/wasm_stubs.c), it is never replaced by a shape.
# inih is served by web/ini_compat.c (inih r55's parser; Debian's libinih
# source is not in the archive mirror), OpenMP is off (its pragmas are
# guarded by _OPENMP in the sources).
set(SOMAC_WASM_SOURCES ${SOMAC_SOURCES})
list(FILTER SOMAC_WASM_SOURCES EXCLUDE REGEX "^src/(measure|push|mc|nav)/|^src/solve/hybrid\\.c$")

add_library(somac_wasm STATIC ${SOMAC_WASM_SOURCES} web/ini_compat.c web/wasm_stubs.c)
target_include_directories(somac_wasm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                                   ${CMAKE_CURRENT_SOURCE_DIR}/web/stub_include)
target_link_libraries(somac_wasm PUBLIC m)

# The module the page loads: wasm embedded in the JS (SINGLE_FILE), so the
# page works from file:// where browsers refuse to fetch a .wasm.
add_executable(somac_web web/wasm_api.c)
target_include_directories(somac_web PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(somac_web PRIVATE -Wno-missing-prototypes)
target_link_libraries(somac_web PRIVATE somac_wasm)
set_target_properties(somac_web PROPERTIES OUTPUT_NAME somac_wasm SUFFIX ".js")
target_link_options(somac_web PRIVATE -sSINGLE_FILE=1 -sMODULARIZE=1
  -sEXPORT_NAME=createSomacModule -sALLOW_MEMORY_GROWTH=1 -sENVIRONMENT=web,node
  "-sEXPORTED_RUNTIME_METHODS=['ccall','cwrap','UTF8ToString']")

# The native benchmark, compiled to wasm and run by node (same code, same
# machine): bench/bench.c's stage solves and shapes.
add_executable(somac_bench_wasm bench/bench.c)
target_include_directories(somac_bench_wasm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(somac_bench_wasm PRIVATE somac_wasm)
set_target_properties(somac_bench_wasm PROPERTIES SUFFIX ".js")
target_link_options(somac_bench_wasm PRIVATE -sSINGLE_FILE=1 -sENVIRONMENT=node -sALLOW_MEMORY_GROWTH=1)
