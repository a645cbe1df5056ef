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
