cmake_minimum_required(VERSION 3.16)
project(somac VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SOMAC_WERROR "Treat warnings as errors" OFF)
option(SOMAC_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SOMAC_TESTS "Build the test suite (needs Check)" ON)

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
find_package(OpenMP REQUIRED COMPONENTS C)

add_compile_definitions(_DEFAULT_SOURCE)
add_compile_options(-Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
if(SOMAC_WERROR)
  add_compile_options(-Werror)
endif()
if(SOMAC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

set(SOMAC_SOURCES
  src/util/dense.c src/util/vec3.c
  src/io/units.c src/io/keys.c src/io/text.c src/io/csv.c src/io/design_file.c
  src/field/source.c src/field/cel.c src/field/uniform.c src/field/loop.c src/field/coil_pair.c
  src/field/coil_system.c src/field/cylinder.c src/field/sum.c
  src/model/status.c src/model/design.c src/model/context.c src/model/magnet.c src/model/chain.c src/model/equilibrium.c src/model/state.c
  src/solve/solve.c src/solve/check.c src/solve/hybrid.c src/solve/relax.c
  src/analysis/stage.c src/analysis/stiffness.c src/analysis/advance.c src/analysis/metrics.c
  src/analysis/shape.c src/analysis/sweep.c src/analysis/sweep_csv.c
  src/analysis/efficiency.c src/analysis/reproduce.c
  src/spring/wahl.c src/spring/catalog.c src/spring/select.c
  src/measure/index.c src/measure/measurements.c src/measure/triangulate.c src/measure/register.c src/measure/synth.c
  src/measure/validate.c src/measure/calibrate.c)

# One set of objects for both libraries.
add_library(somac_obj OBJECT ${SOMAC_SOURCES})
set_target_properties(somac_obj PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(somac_obj PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(somac_obj PUBLIC PkgConfig::GSL PkgConfig::INIH OpenMP::OpenMP_C m)

add_library(somac_static STATIC $<TARGET_OBJECTS:somac_obj>)
add_library(somac_shared SHARED $<TARGET_OBJECTS:somac_obj>)
foreach(t somac_static somac_shared)
  set_target_properties(${t} PROPERTIES OUTPUT_NAME somac)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${t} PUBLIC PkgConfig::GSL PkgConfig::INIH OpenMP::OpenMP_C m)
endforeach()
set_target_properties(somac_shared PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

add_executable(somac cli/somac.c cli/common.c
  cli/write/diag.c cli/write/outdir.c cli/write/figure.c cli/write/plots.c
  cli/cmd/design.c cli/cmd/shape.c cli/cmd/advance.c cli/cmd/sweep.c cli/cmd/efficiency.c
  cli/cmd/reproduce.c cli/cmd/spring.c cli/cmd/select.c
  cli/cmd/validate.c)
target_include_directories(somac PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(somac PRIVATE somac_static PkgConfig::JANSSON)
target_compile_definitions(somac PRIVATE SOMAC_VERSION_STRING="${PROJECT_VERSION}")

add_executable(somac_bench bench/bench.c)
target_include_directories(somac_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(somac_bench PRIVATE somac_static)

# prefix relative to the .pc file, so the installed tree is relocatable
file(RELATIVE_PATH SOMAC_PC_UP "/r/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/r")
configure_file(somac.pc.in ${CMAKE_CURRENT_BINARY_DIR}/somac.pc @ONLY)
install(TARGETS somac somac_static somac_shared
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/somac.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/somac DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/somac.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES docs/somac.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

if(SOMAC_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The README's C example, built against the installed-style header.
add_executable(example_table1 examples/table1.c)
target_link_libraries(example_table1 PRIVATE somac_static)
if(SOMAC_TESTS)
  add_test(NAME example_table1 COMMAND example_table1)
  set_tests_properties(example_table1 PROPERTIES
    PASS_REGULAR_EXPRESSION "k_b,1 = 3.81 e-5.*k_b,6 = 23.17 e-5.*d_max = 0.3331 mm")
endif()

# The synthetic example measurements in data/ are made by this program;
# tests/CMakeLists.txt checks that the shipped files are what it writes.
add_executable(make_example tools/make_example.c)
target_link_libraries(make_example PRIVATE somac_static)

# Field-source timings (ns per evaluation).
add_executable(somac_bench_field bench/bench_field.c)
target_link_libraries(somac_bench_field PRIVATE somac_static)

# Performance (issue 15): the O(t) Newton step, the batch kernel, the number printer.
target_sources(somac_obj PRIVATE src/solve/structured.c)
target_sources(somac_obj PRIVATE src/util/numfmt.c)
target_sources(somac_obj PRIVATE src/solve/batch.c)
# the batch kernel: vector sqrt needs no errno, if-converted selects no traps
# (neither changes a result; no -ffast-math); libmvec has the vector sin, cos
set_source_files_properties(src/solve/batch.c PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
foreach(t somac_obj somac_static somac_shared)
  target_link_libraries(${t} PUBLIC mvec)
endforeach()
target_sources(somac_obj PRIVATE src/analysis/batch_advance.c)
