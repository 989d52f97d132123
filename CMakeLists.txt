cmake_minimum_required(VERSION 3.18)
project(icejam VERSION 0.1.0 LANGUAGES C)

# Release by default: the models are numerical codes, a Debug build is 10x slower.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ICEJAM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets (tests/fuzz/): needs clang; implies ICEJAM_SANITIZE.
option(ICEJAM_FUZZ "Build the libFuzzer targets and their bounded runs (clang)" OFF)
option(ICEJAM_WERROR "Treat warnings as errors" OFF)
option(ICEJAM_VALIDATE "Runtime assertions in the numerics (docs/verification.md, \"Validate build\")" OFF)
# Instruction set: "auto" uses x86-64-v3 (AVX2, BMI2) when the build machine
# has it, "x86-64-v3" forces it, "baseline" keeps plain x86-64. v3 comes
# with -mno-fma: -ffp-contract=off keeps GCC from fusing a multiply and an
# add, but GCC 12's SLP vectorizer still forms vfmaddsub/vfmsubadd from
# them (it did in q4_axes inlined into add_floe_raw); without FMA
# instructions the DEM gives the same bits in both builds (dem_samebits,
# launch/same_bits.sh); the wider instructions make it about twice as fast
# as the baseline build (docs/bench-dem.md). A binary built with v3 does
# not run on an older CPU.
set(ICEJAM_ARCH "auto" CACHE STRING "auto | x86-64-v3 | baseline")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON)   # POSIX/GNU: clock_gettime, strdup, M_PI

find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
# message authentication (common/auth.c): HMAC-SHA-512-256, BLAKE2b, random keys
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(OpenMP REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)

# SuiteSparse ships no CMake config on Debian 12: find KLU and its helpers by hand.
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib klu amd colamd btf suitesparseconfig)
  find_library(SS_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND KLU_LIBRARIES ${SS_${lib}_LIBRARY})
endforeach()
add_library(icejam_klu INTERFACE)
target_include_directories(icejam_klu INTERFACE ${KLU_INCLUDE_DIR})
target_link_libraries(icejam_klu INTERFACE ${KLU_LIBRARIES})

add_library(icejam_hdf5 INTERFACE)
target_include_directories(icejam_hdf5 INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(icejam_hdf5 INTERFACE ${HDF5_HL_LIBRARIES} ${HDF5_C_LIBRARIES})
target_compile_definitions(icejam_hdf5 INTERFACE ${HDF5_DEFINITIONS})

# Project-wide compile options live on an interface target, not in global flags.
add_library(icejam_options INTERFACE)
target_compile_options(icejam_options INTERFACE
  -Wall -Wextra -Wshadow -Wno-unused-parameter -Wformat=2 -Wstrict-prototypes
  -Werror=implicit-function-declaration -ffp-contract=off)
if(ICEJAM_WERROR)
  target_compile_options(icejam_options INTERFACE -Werror)
endif()
if(ICEJAM_VALIDATE)
  target_compile_definitions(icejam_options INTERFACE ICEJAM_VALIDATE=1)
endif()
if(ICEJAM_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ICEJAM_FUZZ needs clang (CC=clang), not ${CMAKE_C_COMPILER_ID}")
  endif()
  set(ICEJAM_SANITIZE ON)
  # Coverage feedback for libFuzzer in every library; only tests/fuzz/ links
  # the fuzzer's main.
  target_compile_options(icejam_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(ICEJAM_SANITIZE)
  # -fno-sanitize-recover: a UBSan finding aborts the program, so a test
  # whose services log to files still fails on it. float-cast-overflow (a
  # double outside the range of the integer it is converted to) is not part
  # of -fsanitize=undefined in GCC or in clang: it is asked for by name.
  target_compile_options(icejam_options INTERFACE -fsanitize=address,undefined,float-cast-overflow
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(icejam_options INTERFACE -fsanitize=address,undefined,float-cast-overflow)
endif()
target_link_libraries(icejam_options INTERFACE m)
# Math functions never set errno here (nothing reads it): sqrt becomes one
# instruction without the error branch. Same results.
target_compile_options(icejam_options INTERFACE -fno-math-errno)
if(ICEJAM_ARCH STREQUAL "auto")
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT CMAKE_CROSSCOMPILING)
    include(CheckCSourceRuns)
    set(CMAKE_REQUIRED_QUIET ON)
    check_c_source_runs("int main(void) { __builtin_cpu_init(); return __builtin_cpu_supports(\"x86-64-v3\") ? 0 : 1; }"
      ICEJAM_HOST_X86_64_V3)
    unset(CMAKE_REQUIRED_QUIET)
    if(ICEJAM_HOST_X86_64_V3)
      target_compile_options(icejam_options INTERFACE -march=x86-64-v3 -mno-fma)
    endif()
  endif()
elseif(ICEJAM_ARCH STREQUAL "x86-64-v3")
  target_compile_options(icejam_options INTERFACE -march=x86-64-v3 -mno-fma)
elseif(NOT ICEJAM_ARCH STREQUAL "baseline")
  message(FATAL_ERROR "ICEJAM_ARCH must be auto, x86-64-v3 or baseline (got '${ICEJAM_ARCH}')")
endif()

add_subdirectory(messages)
add_subdirectory(common)
add_subdirectory(flow_service)
add_subdirectory(dem_service)
add_subdirectory(tools)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
