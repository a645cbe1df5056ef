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
  src/design.c src/magnet.c src/chain.c src/equilibrium.c src/solve.c
  src/stiffness.c src/advance.c src/shape.c src/sweep.c src/efficiency.c src/reproduce.c src/spring.c src/measure.c src/register.c src/validate.c
  src/csv.c src/units.c src/design_file.c)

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

add_executable(somac cli/somac.c cli/common.c cli/outdir.c cli/figure.c cli/plots.c
  cli/cmd_design.c cli/cmd_shape.c cli/cmd_advance.c cli/cmd_sweep.c cli/cmd_efficiency.c
  cli/cmd_reproduce.c cli/cmd_spring.c cli/cmd_select.c
  cli/cmd_validate.c)
target_include_directories(somac PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli ${CMAKE_CURRENT_SOURCE_DIR}/src)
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

# Fuzz harnesses: replay drivers and ctest fuzz_regressions_* always; libFuzzer with -DSOMAC_FUZZ=ON
add_subdirectory(fuzz)
