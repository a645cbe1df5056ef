pkg_check_modules(CHECK REQUIRED IMPORTED_TARGET check)

foreach(t test_model test_design test_input test_analysis test_spring test_validate)
  add_executable(${t} ${t}.c)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${t} PRIVATE somac_static PkgConfig::CHECK)
  add_test(NAME ${t} COMMAND ${t})
  set_tests_properties(${t} PROPERTIES ENVIRONMENT "CK_FORK=no;SOMAC_DATA=${CMAKE_SOURCE_DIR}/tests/data")
endforeach()

# Field sources (include/somac/field.h).
add_executable(test_field test_field.c)
target_link_libraries(test_field PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_field COMMAND test_field)
set_tests_properties(test_field PROPERTIES ENVIRONMENT "CK_FORK=no")
# The field layer's fast paths against the plain ones, bit for bit (issue 15).
add_executable(test_field_fast test_field_fast.c)
target_include_directories(test_field_fast PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_field_fast PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_field_fast COMMAND test_field_fast)
set_tests_properties(test_field_fast PROPERTIES ENVIRONMENT "CK_FORK=no")

add_test(NAME test_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:somac>
                 ${CMAKE_CURRENT_SOURCE_DIR}/cli_cases.txt ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_test(NAME test_reproduce
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_reproduce.sh $<TARGET_FILE:somac>)

# The synthetic examples in data/ are exactly what tools/make_example.c writes.
add_test(NAME example_data_reproducible
         COMMAND sh -c "d=$(mktemp -d) && $<TARGET_FILE:make_example> \"$d\" && for f in example_measurements.csv example_pixels.csv example_cameras.txt; do cmp \"$d/$f\" '${CMAKE_SOURCE_DIR}/data/'$f || exit 1; done; rm -rf \"$d\"")

# The layer order of src/ (written once, in the script) and the public headers.
add_test(NAME test_layers
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_layers.sh ${CMAKE_SOURCE_DIR}/src
                 ${CMAKE_SOURCE_DIR}/cli)
add_test(NAME test_headers
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_headers.sh ${CMAKE_C_COMPILER}
                 ${CMAKE_SOURCE_DIR}/include)

# stdout is checked at exit: help, version and results to a full device fail (issue 8)
add_test(NAME cli_stdout_full
         COMMAND sh -c "for a in --help --version 'design --help' design; do if $<TARGET_FILE:somac> $a >/dev/full 2>/dev/null; then echo \"somac $a >/dev/full exited 0\"; exit 1; fi; done")

# Fault tests of the output path (issue 8): read-only parent, disk full, failed
# rename and write, signals, gnuplot absent or failing, hostile paths.  Cases
# needing root and tmpfs print "skip:" and pass.
add_test(NAME test_faults
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_faults.sh $<TARGET_FILE:somac>)

# The O(t) Newton step against the dense LU; the batch kernel against the
# scalar path; the shortest round-trip number printer (issue 15).
foreach(t test_solve test_solve_fmt test_batch)
  add_executable(${t} ${t}.c)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_compile_definitions(${t} PRIVATE SOMAC_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
  target_link_libraries(${t} PRIVATE somac_static PkgConfig::CHECK)
  add_test(NAME ${t} COMMAND ${t})
  set_tests_properties(${t} PROPERTIES ENVIRONMENT "CK_FORK=no")
endforeach()
# The frictional push (include/somac/push.h).
add_executable(test_push test_push.c)
target_include_directories(test_push PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_push PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_push COMMAND test_push)
set_tests_properties(test_push PROPERTIES ENVIRONMENT "CK_FORK=no")

# Tolerance study (issue 14): zero tolerances, one-factor Sobol indices,
# thread and split invariance, bad [tolerance] sections.
add_executable(test_tolerance test_tolerance.c)
target_include_directories(test_tolerance PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_tolerance PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_tolerance COMMAND test_tolerance)
set_tests_properties(test_tolerance PROPERTIES ENVIRONMENT "CK_FORK=no")

# somac tolerance and somac-mpi from the command line; the rank invariance
# runs only where mpirun exists.
find_program(SOMAC_MPIRUN NAMES mpirun mpiexec)
if(TARGET somac_mpi AND SOMAC_MPIRUN)
  add_test(NAME test_tolerance_cli
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_tolerance.sh $<TARGET_FILE:somac>
                   $<TARGET_FILE:somac_mpi> ${SOMAC_MPIRUN})
else()
  add_test(NAME test_tolerance_cli
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_tolerance.sh $<TARGET_FILE:somac>)
endif()

# Python bindings (issue 13): pytest with the interpreter the module was built
# for (exit 77, skipped, when that interpreter has no pytest); the tutorial
# writes its figures into the build tree.  Not in the sanitizer build.
if(SOMAC_PYTHON)
  set(SOMAC_PY_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "PYTHONDONTWRITEBYTECODE=1"
      "SOMAC_CLI=$<TARGET_FILE:somac>" "SOMAC_DATA=${CMAKE_SOURCE_DIR}/data" "MPLBACKEND=Agg")
  add_test(NAME test_python
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/python/run_pytest.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_python.py)
  add_test(NAME python_tutorial
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/examples/tutorial.py
                   ${CMAKE_BINARY_DIR}/python_tutorial)
  set_tests_properties(test_python python_tutorial PROPERTIES
                       ENVIRONMENT "${SOMAC_PY_ENV}" SKIP_RETURN_CODE 77)
elseif(SOMAC_SANITIZE)
  add_test(NAME test_python
           COMMAND sh -c "echo 'skipped: the Python bindings are not built with SOMAC_SANITIZE=ON (an unsanitised python cannot load ASan objects); the -Werror build runs them'; exit 77")
  set_tests_properties(test_python PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The browser explorer (issue 17): the page in headless Chromium against the
# native CLI.  Needs emcc, chromium, node and npm (scripts/setup.sh); without
# them the test reports SKIPPED with the reason.
find_program(SOMAC_EMCC emcc)
find_program(SOMAC_CHROMIUM chromium)
find_program(SOMAC_NODE node)
if(NOT SOMAC_EMCC OR NOT SOMAC_CHROMIUM OR NOT SOMAC_NODE)
  message(STATUS "web_browser: emcc, chromium or node not found; the browser test will be skipped")
endif()
add_test(NAME web_browser
         COMMAND sh ${CMAKE_SOURCE_DIR}/web/test/run.sh $<TARGET_FILE:somac> ${CMAKE_BINARY_DIR}/web-dist)
set_tests_properties(web_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)

# The wasm build's inih parser (web/ini_compat.c) against Debian's libinih.
add_executable(web_ini_compat_test ${CMAKE_SOURCE_DIR}/web/test/ini_compat_test.c
               ${CMAKE_SOURCE_DIR}/web/ini_compat.c)
set_source_files_properties(${CMAKE_SOURCE_DIR}/web/ini_compat.c PROPERTIES
  COMPILE_DEFINITIONS "ini_parse_stream=web_ini_parse_stream")
target_link_libraries(web_ini_compat_test PRIVATE PkgConfig::INIH)
add_test(NAME web_ini_compat COMMAND web_ini_compat_test)

# The equilibrium in a field source (issue 10).
add_executable(test_source_eq test_source_eq.c)
target_include_directories(test_source_eq PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_source_eq PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_source_eq COMMAND test_source_eq)
set_tests_properties(test_source_eq PROPERTIES ENVIRONMENT "CK_FORK=no;SOMAC_ROOT=${CMAKE_SOURCE_DIR}")

# Bronchoscopic navigation (issue 11); the shipped phantom is what
# tools/make_phantom.c writes.
add_executable(test_nav test_nav.c)
target_link_libraries(test_nav PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_nav COMMAND test_nav)
set_tests_properties(test_nav PROPERTIES ENVIRONMENT
  "CK_FORK=no;SOMAC_PHANTOM=${CMAKE_SOURCE_DIR}/data/phantom_bronchial.json")
add_test(NAME phantom_data_reproducible
         COMMAND sh -c "$<TARGET_FILE:make_phantom> | cmp - '${CMAKE_SOURCE_DIR}/data/phantom_bronchial.json'")

# The benchmarks run once in CI as a smoke test (they must run to the end and
# print their tables); their numbers are read from a quiet machine, never here.
add_test(NAME bench_smoke
         COMMAND sh -c "$<TARGET_FILE:somac_bench> --repeat 1 && $<TARGET_FILE:somac_bench_field> --repeat 1 && $<TARGET_FILE:somac_bench_push> --repeat 1 && $<TARGET_FILE:somac_bench_tolerance> 200 1")
set_tests_properties(bench_smoke PROPERTIES TIMEOUT 600)
add_test(NAME test_manpage COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_manpage.sh $<TARGET_FILE:somac> ${CMAKE_SOURCE_DIR})

# The one error convention and the free functions of the public API (issue 12).
add_executable(test_api test_api.c)
target_link_libraries(test_api PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_api COMMAND test_api)
set_tests_properties(test_api PROPERTIES ENVIRONMENT "CK_FORK=no")

# The README's C programs, compiled with -std=c11 -Wall -Wextra -Werror against
# an install into a temporary prefix and run there (issue 12).
if(SOMAC_SANITIZE)
  set(SOMAC_README_CFLAGS "-fsanitize=address,undefined")
else()
  set(SOMAC_README_CFLAGS "")
endif()
add_test(NAME readme_c_snippets
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_readme_c.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_C_COMPILER} "${SOMAC_README_CFLAGS}")

# The sweep CSV: exact round trip of every number, the same text on any
# thread count, solver noise as 0 (issue 15 item 3, issue 12 item 7).
add_executable(test_sweep_csv test_sweep_csv.c)
target_link_libraries(test_sweep_csv PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_sweep_csv COMMAND test_sweep_csv)
set_tests_properties(test_sweep_csv PROPERTIES ENVIRONMENT "CK_FORK=no")
# provenance.json beside every CSV output (issue 12 item 7)
add_test(NAME test_provenance
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_provenance.sh $<TARGET_FILE:somac>)
# The CLI's JSON text: reals read back bit for bit, jansson's layout (issue 15)
add_executable(test_json_dump test_json_dump.c ${CMAKE_SOURCE_DIR}/cli/json_dump.c)
target_include_directories(test_json_dump PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/cli)
target_link_libraries(test_json_dump PRIVATE somac_static PkgConfig::CHECK PkgConfig::JANSSON)
add_test(NAME test_json_dump COMMAND test_json_dump)
set_tests_properties(test_json_dump PROPERTIES ENVIRONMENT "CK_FORK=no")
# cairo loaded at run time: not by commands without figures; a one-line error
# when it cannot be loaded (issue 15)
add_test(NAME test_cairo_load
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_cairo_load.sh $<TARGET_FILE:somac>)

# somac_reproduce() on threads: the same bits on any thread count and as its
# parts computed alone (issue 15).
add_executable(test_reproduce_threads test_reproduce_threads.c)
target_link_libraries(test_reproduce_threads PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_reproduce_threads COMMAND test_reproduce_threads)
set_tests_properties(test_reproduce_threads PROPERTIES ENVIRONMENT "CK_FORK=no")
# results.json of reproduce streamed from the reproduction: the bytes of the
# jansson tree it was built from (issue 15)
pkg_check_modules(RJ_CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(RJ_DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(Threads REQUIRED)
add_executable(test_reproduce_json test_reproduce_json.c
  ${CMAKE_SOURCE_DIR}/cli/common.c ${CMAKE_SOURCE_DIR}/cli/results.c
  ${CMAKE_SOURCE_DIR}/cli/json_dump.c ${CMAKE_SOURCE_DIR}/cli/reproduce_json.c
  ${CMAKE_SOURCE_DIR}/cli/write/diag.c ${CMAKE_SOURCE_DIR}/cli/write/outdir.c
  ${CMAKE_SOURCE_DIR}/cli/write/figure.c ${CMAKE_SOURCE_DIR}/cli/write/canvas.c)
target_include_directories(test_reproduce_json PRIVATE ${CMAKE_SOURCE_DIR}/src
  ${CMAKE_SOURCE_DIR}/cli ${RJ_CAIRO_INCLUDE_DIRS})
target_link_libraries(test_reproduce_json PRIVATE somac_static PkgConfig::CHECK
  PkgConfig::JANSSON PkgConfig::RJ_DEFLATE Threads::Threads ${CMAKE_DL_LIBS})
add_test(NAME test_reproduce_json COMMAND test_reproduce_json)
set_tests_properties(test_reproduce_json PROPERTIES ENVIRONMENT "CK_FORK=no")
# somac_format_g(): snprintf's %.*g string for string (issue 15)
add_executable(test_format_g test_format_g.c)
target_link_libraries(test_format_g PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_format_g COMMAND test_format_g)
set_tests_properties(test_format_g PROPERTIES ENVIRONMENT "CK_FORK=no")

# The thread team (util/team.c) and the sweep's progress on it (issue 15).
add_executable(test_team test_team.c)
target_include_directories(test_team PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(test_team PRIVATE somac_static PkgConfig::CHECK)
add_test(NAME test_team COMMAND test_team)
set_tests_properties(test_team PROPERTIES ENVIRONMENT "CK_FORK=no")
