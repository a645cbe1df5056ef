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
option(SOMAC_WASM "WebAssembly build for the browser explorer (emcmake; web/wasm.cmake)" OFF)

include(GNUInstallDirs)
if(NOT SOMAC_WASM)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
find_package(OpenMP REQUIRED COMPONENTS C)
# Random123 (header-only counter-based RNG) for the tolerance study (src/mc/).
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
endif()

add_compile_definitions(_DEFAULT_SOURCE)
add_compile_options(-Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
# clang (the libFuzzer build) declines to vectorise some "omp simd" loops (the
# batch kernel's, the spring trigonometry's) and warns for each copy; the
# loops stay correct scalar code there, and GCC (the tested build) vectorises
if(CMAKE_C_COMPILER_ID MATCHES "Clang")
  add_compile_options(-Wno-pass-failed)
endif()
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
  src/spring/wahl.c src/spring/catalogue.c src/spring/select.c
  src/measure/index.c src/measure/measurements.c src/measure/triangulate.c src/measure/register.c src/measure/synth.c
  src/measure/validate.c src/measure/calibrate.c
  src/util/msg.c src/util/stats.c src/spring/search.c src/analysis/paper.c
  src/push/bodies.c src/push/energy.c src/push/step.c src/push/push.c
  src/mc/spec.c src/mc/sample.c src/mc/stats.c src/mc/study.c)
# Field sources in the equilibrium and their analyses (issue 10).
list(APPEND SOMAC_SOURCES src/model/field_eq.c src/model/source_spec.c src/analysis/advance_source.c src/field/lines.c)
# Performance (issue 15): the O(t) Newton step, the number printer, the batch
# kernel (in wasm too: there without OpenMP or libmvec, its scalar fallback).
list(APPEND SOMAC_SOURCES src/solve/structured.c src/util/numfmt.c src/solve/batch.c
     src/analysis/batch_advance.c)
# The sweep's threads: the caller's and POSIX threads, each started on a CPU
# of its own (issue 15).
list(APPEND SOMAC_SOURCES src/util/team.c)

if(SOMAC_WASM)
  include(web/wasm.cmake)
  return()
endif()

# Buildable-design optimisation with NLopt (issue 12; not in the WASM build).
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
list(APPEND SOMAC_SOURCES src/optimize/optimize.c)

# One set of objects for both libraries.
add_library(somac_obj OBJECT ${SOMAC_SOURCES})
set_target_properties(somac_obj PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(somac_obj PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(somac_obj PUBLIC PkgConfig::GSL PkgConfig::INIH OpenMP::OpenMP_C m)
target_link_libraries(somac_obj PUBLIC PkgConfig::NLOPT)

add_library(somac_static STATIC $<TARGET_OBJECTS:somac_obj>)
add_library(somac_shared SHARED $<TARGET_OBJECTS:somac_obj>)
foreach(t somac_static somac_shared)
  set_target_properties(${t} PROPERTIES OUTPUT_NAME somac)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${t} PUBLIC PkgConfig::GSL PkgConfig::INIH OpenMP::OpenMP_C m)
  target_link_libraries(${t} PUBLIC PkgConfig::NLOPT)
endforeach()
set_target_properties(somac_shared PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

add_executable(somac cli/somac.c cli/common.c
  cli/write/diag.c cli/write/outdir.c cli/write/figure.c cli/write/plots.c
  cli/cmd/design.c cli/cmd/shape.c cli/cmd/advance.c cli/cmd/sweep.c cli/cmd/efficiency.c
  cli/cmd/reproduce.c cli/cmd/spring.c cli/cmd/select.c
  cli/cmd/validate.c cli/cmd/push.c
  cli/results.c cli/cmd/tolerance.c
  cli/cmd/field.c cli/cmd/actuate.c)
target_sources(somac PRIVATE cli/cmd/optimize.c) # issue 12
target_include_directories(somac PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(somac PRIVATE somac_static PkgConfig::JANSSON)
target_compile_definitions(somac PRIVATE SOMAC_VERSION_STRING="${PROJECT_VERSION}")

add_executable(somac_bench bench/bench.c)
target_include_directories(somac_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(somac_bench PRIVATE somac_static)

# somac-mpi: the tolerance study over MPI ranks (issue 14), built whenever
# MPI is found.  It reuses the CLI's objects; libsomac never links MPI.
find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  add_executable(somac_mpi mpi/somac_mpi.c cli/common.c
    cli/write/diag.c cli/write/outdir.c cli/write/figure.c cli/cmd/tolerance.c)
  set_target_properties(somac_mpi PROPERTIES OUTPUT_NAME somac-mpi)
  target_include_directories(somac_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  target_link_libraries(somac_mpi PRIVATE somac_static PkgConfig::JANSSON MPI::MPI_C)
endif()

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
# The documents the man pages point to, under share/doc/somac with the
# README's relative links kept (docs/MODEL.md, docs/python.md, docs/img/).
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES docs/MODEL.md docs/python.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(DIRECTORY docs/img DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
if(MPI_C_FOUND)
  install(TARGETS somac_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES docs/somac-mpi.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()

# Python bindings (issue 13): python/ builds the module into build/python/somac.
# Debian's interpreter (numpy from apt) is preferred to one found first on PATH.
# An unsanitised python cannot load ASan/UBSan objects, so the sanitizer build
# leaves the bindings out (tests/CMakeLists.txt reports test_python as skipped).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the bindings")
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND AND NOT SOMAC_SANITIZE)
  set(SOMAC_PYTHON_DEFAULT ON)
else()
  set(SOMAC_PYTHON_DEFAULT OFF)
endif()
option(SOMAC_PYTHON "Build the Python bindings (python3-dev, python3-numpy)" ${SOMAC_PYTHON_DEFAULT})
if(SOMAC_PYTHON AND SOMAC_SANITIZE)
  message(STATUS "SOMAC_PYTHON: off in the sanitizer build (python cannot load ASan objects)")
  set(SOMAC_PYTHON OFF)
elseif(SOMAC_PYTHON AND NOT Python3_FOUND)
  message(FATAL_ERROR "SOMAC_PYTHON=ON needs Python3 with Development.Module and NumPy "
                      "(apt-get install python3-dev python3-numpy)")
endif()
if(SOMAC_PYTHON)
  add_subdirectory(python)
endif()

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

# Performance (issue 15): the sources are in SOMAC_SOURCES above.
# the batch kernel: vector sqrt needs no errno, if-converted selects no traps
# (neither changes a result; no -ffast-math), FMA contraction (to rounding, as
# libmvec); libmvec has the vector sin, cos
set_source_files_properties(src/solve/batch.c PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-ffp-contract=fast")
foreach(t somac_obj somac_static somac_shared)
  target_link_libraries(${t} PUBLIC mvec)
endforeach()
# Tolerance-study throughput (issue 14): solves/s/core, 1 vs 2 threads.
add_executable(somac_bench_tolerance bench/bench_tolerance.c)
target_link_libraries(somac_bench_tolerance PRIVATE somac_static)
# Fuzz harnesses: replay drivers and ctest fuzz_regressions_* always; libFuzzer with -DSOMAC_FUZZ=ON
add_subdirectory(fuzz)

# The frictional push: one 15 mm push of each catheter.
add_executable(somac_bench_push bench/bench_push.c)
target_link_libraries(somac_bench_push PRIVATE somac_static)

# The browser explorer (issue 17): `somac explore` copies the built page
# (scripts/build_web.sh -> web/dist/) into a directory; installed with the
# library as share/somac/web when it has been built.
target_sources(somac PRIVATE cli/cmd/explore.c)
target_compile_definitions(somac PRIVATE
  SOMAC_WEB_BUILD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web/dist"
  SOMAC_WEB_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/somac/web")
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/web/dist/ DESTINATION ${CMAKE_INSTALL_DATADIR}/somac/web
        OPTIONAL)

# Bronchoscopic navigation, simulated (issue 11): the phantom reader links
# jansson into the library.
target_sources(somac_obj PRIVATE src/nav/phantom.c src/nav/camera.c src/nav/navigate.c)
target_link_libraries(somac_obj PUBLIC PkgConfig::JANSSON)
target_link_libraries(somac_static PUBLIC PkgConfig::JANSSON)
target_link_libraries(somac_shared PUBLIC PkgConfig::JANSSON)
add_executable(make_phantom tools/make_phantom.c)
target_link_libraries(make_phantom PRIVATE m)
target_sources(somac PRIVATE cli/cmd/navigate.c cli/write/png.c)
# Simulated navigation timings (issue 11).
add_executable(somac_bench_nav bench/bench_nav.c)
target_link_libraries(somac_bench_nav PRIVATE somac_static)
# The scalar solve (issue 15): sqrt without errno so that the interaction
# loop over springs vectorises; no result changes (no -ffast-math).
set_source_files_properties(src/model/equilibrium.c src/model/magnet.c src/model/chain.c
  src/model/state.c src/solve/solve.c src/solve/structured.c
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-ffp-contract=fast")

# A 10^5-case sweep on 1 and 2 threads, library and CLI process (issue 15).
add_executable(somac_bench_sweep bench/bench_sweep.c)
target_include_directories(somac_bench_sweep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(somac_bench_sweep PRIVATE somac_static)
target_compile_definitions(somac_bench_sweep PRIVATE SOMAC_CLI_PATH="$<TARGET_FILE:somac>")
add_dependencies(somac_bench_sweep somac)
# JSON text with shortest round-trip reals (cli/json_dump.c, issue 15)
target_sources(somac PRIVATE cli/json_dump.c)
target_sources(somac PRIVATE cli/reproduce_json.c) # results.json of reproduce, streamed
if(TARGET somac_mpi)
  target_sources(somac_mpi PRIVATE cli/json_dump.c)
endif()
# The library parts of reproduce (its gradient study) for bench/bench_reproduce.py
add_executable(somac_bench_reproduce bench/bench_reproduce.c)
target_link_libraries(somac_bench_reproduce PRIVATE somac_static)

# Figures drawn in process (issue 12 item 8, issue 15 item 3): cli/write/canvas.c
# on cairo (recording, SVG, PDF surfaces), PNG written by figure.c (libdeflate: CRC-32,
# Adler-32), two threads.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-pdf)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(Threads REQUIRED)
foreach(t somac somac_mpi)
  if(TARGET ${t})
    target_sources(${t} PRIVATE cli/write/canvas.c)
    # cairo's headers only: canvas.c loads libcairo.so.2 with dlopen when a
    # figure is drawn, so other commands start without its ~20 libraries
    target_include_directories(${t} PRIVATE ${CAIRO_INCLUDE_DIRS})
    target_compile_options(${t} PRIVATE ${CAIRO_CFLAGS_OTHER})
    target_link_libraries(${t} PRIVATE PkgConfig::LIBDEFLATE Threads::Threads ${CMAKE_DL_LIBS})
  endif()
endforeach()
# The equilibrium in a field source: its loop over springs' interaction
# torques vectorises (sqrt without errno; no result changes, no -ffast-math).
set_source_files_properties(src/model/field_eq.c
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
# Start and exit cost of the somac process (issue 15): the CLI executable
# links the static archives of GSL, GSL CBLAS, inih, jansson, libdeflate and
# libgomp where they are found beside the shared libraries (Debian's -dev
# packages and libgcc-12-dev ship them); libc, libm, libmvec and libnlopt (no
# archive) stay shared.  Six fewer libraries to map and relocate: about 50
# fewer page faults and 0.4-0.6 ms less per process.  Only the somac target: the
# libraries, the Python module, tests and benchmarks link as before.  The
# dependencies' imported targets choose per consumer, through the property
# SOMAC_STATIC_DEPS of the target being linked; a library without an archive
# stays shared.  Off in the sanitizer and fuzz builds (they check the code,
# not its start; they link as before) and with a compiler other than GCC
# (clang's OpenMP runtime is libomp, not libgomp).
option(SOMAC_STATIC_DEPS "Link the somac CLI against its dependencies' static archives where found" ON)
if(SOMAC_STATIC_DEPS AND CMAKE_C_COMPILER_ID STREQUAL "GNU" AND NOT SOMAC_SANITIZE
   AND NOT SOMAC_FUZZ)
  foreach(dep PkgConfig::GSL PkgConfig::INIH PkgConfig::JANSSON PkgConfig::LIBDEFLATE
              OpenMP::OpenMP_C)
    get_target_property(libs ${dep} INTERFACE_LINK_LIBRARIES)
    set(chosen "")
    foreach(lib IN LISTS libs)
      string(REGEX MATCH "^(.*)/lib([^/]+)\\.so$" so "${lib}")
      set(dir "${CMAKE_MATCH_1}")
      set(name "${CMAKE_MATCH_2}")
      # glibc's parts stay shared (their archives are for -static links)
      if(so AND NOT name MATCHES "^(c|m|mvec|dl|pthread|rt)$")
        string(MAKE_C_IDENTIFIER "SOMAC_STATIC_${name}" var)
        find_library(${var} NAMES lib${name}.a HINTS "${dir}" NO_DEFAULT_PATH)
        mark_as_advanced(${var})
        if(${var})
          set(lib "$<IF:$<BOOL:$<TARGET_PROPERTY:SOMAC_STATIC_DEPS>>,${${var}},${lib}>")
        endif()
      endif()
      list(APPEND chosen "${lib}")
    endforeach()
    set_property(TARGET ${dep} PROPERTY INTERFACE_LINK_LIBRARIES "${chosen}")
  endforeach()
  set_property(TARGET somac PROPERTY SOMAC_STATIC_DEPS ON)
  # no DT_NEEDED for a library nothing is taken from (Debian's GCC default)
  target_link_options(somac PRIVATE LINKER:--as-needed)
endif()
