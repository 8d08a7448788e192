cmake_minimum_required(VERSION 3.25)
project(pkm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PKM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PKM_WERROR "Treat warnings as errors" OFF)
option(PKM_BUILD_BENCH "Build the Google Benchmark targets" ON)
# OFF builds only the libraries, the services and the pkm command line (what a runtime image or
# the rig installs): no GoogleTest needed.
option(PKM_BUILD_TESTS "Build the tests and register them with CTest" ON)

# Warnings for our own targets only (pkm_warnings is linked PRIVATE).
add_library(pkm_warnings INTERFACE)
target_compile_options(pkm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                              $<$<BOOL:${PKM_WERROR}>:-Werror>)
# GCC 12 reports false maybe-uninitialized warnings inside Eigen's evaluators for
# fixed-capacity (MaxRows) matrices; the warning is about Eigen internals, not our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(pkm_warnings INTERFACE -Wno-maybe-uninitialized)
endif()
if(PKM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)  # Debian libcli11-dev: the argument parser of pkm and the services
find_package(fastrtps REQUIRED)
find_package(fastcdr REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# MuJoCo 2.2 (Debian libmujoco-dev), the MuJoCo plant of libs/sim. Found by hand: its CMake
# package names an include directory Debian does not ship (/usr/include/libqhull_r/), which
# CMake refuses for an imported target.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(pkm_mujoco INTERFACE IMPORTED)
target_include_directories(pkm_mujoco SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(pkm_mujoco INTERFACE ${MUJOCO_LIBRARY})

if(PKM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)

  # Unit tests: registered with the label `unit` and collected in the target pkm_unit_tests,
  # so that the sanitizer pass of deploy/scripts/test.sh builds and runs just these.
  add_custom_target(pkm_unit_tests)
  function(pkm_unit_test target)
    gtest_discover_tests(${target} PROPERTIES LABELS unit)
    add_dependencies(pkm_unit_tests ${target})
  endfunction()
endif()

add_subdirectory(idl)
add_subdirectory(libs)
add_subdirectory(services)
add_subdirectory(deploy)  # install rules: cmake --install build [--prefix P], DESTDIR
if(PKM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(PKM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
