# haselsim: circuit-level electro-mechanical simulator for Peano-HASEL fibres.
# One library (libhaselsim) with the physics and I/O, one thin CLI (haselsim) on top of it.
cmake_minimum_required(VERSION 3.25)
project(haselsim VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(HASEL_WERROR "Treat warnings as errors (CI)" OFF)
option(HASEL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HASEL_BUILD_TESTS "Build the unit tests and benchmarks" ON)
option(HASEL_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang only; tests/fuzz/run.sh)" OFF)

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl>=2.7)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
# The rest of the stack is found now so that a missing package fails early; later modules link it.
pkg_check_modules(NGSPICE REQUIRED IMPORTED_TARGET ngspice)
pkg_check_modules(SECCOMP REQUIRED IMPORTED_TARGET libseccomp)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(MPI COMPONENTS C)
find_program(GNUPLOT_EXECUTABLE gnuplot)

add_library(hasel_warnings INTERFACE)
target_compile_options(hasel_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
  $<$<BOOL:${HASEL_WERROR}>:-Werror>)
if(HASEL_SANITIZE)
  target_compile_options(hasel_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(hasel_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(HASEL_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HASEL_FUZZ needs clang (libFuzzer): configure with CC=clang")
  endif()
  # Coverage for libFuzzer in everything; the harnesses link the fuzzer's main (tests/fuzz).
  target_compile_options(hasel_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(hasel_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)

if(HASEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
