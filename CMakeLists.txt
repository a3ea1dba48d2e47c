# shearjam: sheared-disk DEM engine, job service, fits and dashboard (see README.md).
cmake_minimum_required(VERSION 3.22)
project(shearjam VERSION 0.3.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHEARJAM_TESTS "Build the GoogleTest suite" ON)
option(SHEARJAM_BENCH "Build bench/ programs" ON)
option(SHEARJAM_WERROR "Treat warnings as errors" OFF)
# Debian's shared libhdf5 pulls in libcurl (its S3 driver) and 25 more libraries: loading them
# costs each process about 10 ms (bench/startup). The static archive links only what is used.
# Sanitizer and fuzz builds keep the shared library: their suppressions of HDF5's own free lists
# (tests/fuzz/fuzz_h5_file.cpp) name it.
if(SHEARJAM_SANITIZE OR SHEARJAM_FUZZ)
  set(sj_static_hdf5_default OFF)
else()
  set(sj_static_hdf5_default ON)
endif()
option(SHEARJAM_STATIC_HDF5 "Link HDF5 statically (libhdf5.a)" ${sj_static_hdf5_default})
option(SHEARJAM_NATIVE "Tune for this CPU (-march=native); results may then differ bitwise between machines" OFF)

# The engine's determinism promise rests on no value-changing float optimisations: no -ffast-math, and
# no FMA contraction (which would make results depend on the target ISA).
set(SJ_WARN -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string at -O3 (GCC PR 105329).
  list(APPEND SJ_WARN -Wno-restrict)
endif()
if(SHEARJAM_WERROR)
  list(APPEND SJ_WARN -Werror)
endif()
add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:${SJ_WARN}>" -ffp-contract=off)
if(SHEARJAM_NATIVE)
  add_compile_options(-march=native)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# SHEARJAM_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer on every target, stopping at the
# first report (scripts/sanitize.sh runs the unit tests this way). SHEARJAM_FUZZ: libFuzzer
# targets in tests/fuzz (clang only); it implies the sanitizers, and adds libFuzzer's coverage
# instrumentation to every library so the fuzzers see inside them (scripts/fuzz.sh).
option(SHEARJAM_SANITIZE "Build everything with ASan and UBSan" OFF)
option(SHEARJAM_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; implies SHEARJAM_SANITIZE)" OFF)
if(SHEARJAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SHEARJAM_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  set(SHEARJAM_SANITIZE ON CACHE BOOL "Build everything with ASan and UBSan" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SHEARJAM_SANITIZE)
  set(SJ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all)
  add_compile_options(${SJ_SANITIZERS} -fno-omit-frame-pointer)
  add_link_options(${SJ_SANITIZERS})
endif()

# The engine version is part of every job's dedupe key: bump it when results change.
set(SHEARJAM_ENGINE_VERSION "${PROJECT_VERSION}")

find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(Ceres REQUIRED)
find_package(SQLite3 REQUIRED)
set(HDF5_USE_STATIC_LIBRARIES ${SHEARJAM_STATIC_HDF5})
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

# Include paths start at the repo root: #include "common/dem/box.hpp".
include_directories(${PROJECT_SOURCE_DIR})

add_subdirectory(common)
add_subdirectory(worker)
add_subdirectory(server)
if(SHEARJAM_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(SHEARJAM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
