cmake_minimum_required(VERSION 3.25)
project(sightline VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SIGHTLINE_NATIVE "Compile for the host CPU (-march=native) so the sampler uses its widest SIMD" ON)
option(SIGHTLINE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SIGHTLINE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SIGHTLINE_BUILD_BENCH "Build sightline_bench (Google Benchmark)" ON)
option(SIGHTLINE_FUZZ "Build the libFuzzer targets (clang; every library with ASan+UBSan and coverage)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

add_compile_options(-Wall -Wextra)
if(SIGHTLINE_NATIVE)
  add_compile_options(-march=native)
endif()
# Results must not depend on how the compiler contracts a*b+c: no FMA contraction across
# statements, so the fast kernel and the scalar reference see the same arithmetic.
add_compile_options(-ffp-contract=off)
if(SIGHTLINE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SIGHTLINE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SIGHTLINE_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Includes are rooted at the repository root: #include "core/geometry.h".
function(sightline_library name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cc)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARGN})
endfunction()

sightline_library(sightline_core core Eigen3::Eigen nlohmann_json::nlohmann_json)
target_include_directories(sightline_core PUBLIC ${RANDOM123_INCLUDE_DIR})
sightline_library(sightline_pic pic sightline_core TBB::tbb)
sightline_library(sightline_thc thc sightline_core sightline_pic)
sightline_library(sightline_experiments experiments sightline_thc sightline_pic sightline_core TBB::tbb)
target_compile_definitions(sightline_core PRIVATE
  SIGHTLINE_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/experiments/scenarios")

# Every run record names the build's revision so any result can be replayed exactly.
execute_process(COMMAND git -C ${CMAKE_SOURCE_DIR} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE SIGHTLINE_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE git_result)
if(NOT git_result EQUAL 0 OR NOT SIGHTLINE_GIT_REVISION)
  set(SIGHTLINE_GIT_REVISION unknown)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/.git/logs/HEAD)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/.git/logs/HEAD)
endif()
set_source_files_properties(${CMAKE_SOURCE_DIR}/experiments/run_output.cc PROPERTIES
  COMPILE_DEFINITIONS SIGHTLINE_GIT_REVISION="${SIGHTLINE_GIT_REVISION}")

if(SIGHTLINE_FUZZ)
  # tests/fuzz/<name>_fuzz.cc -> sightline_<name>_fuzz (libFuzzer supplies main).
  file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/*_fuzz.cc)
  foreach(fuzz_source ${fuzz_sources})
    get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
    add_executable(sightline_${fuzz_name} ${fuzz_source})
    target_link_libraries(sightline_${fuzz_name} PRIVATE sightline_core)
    target_link_options(sightline_${fuzz_name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

add_executable(sightline experiments/cli/main.cc)
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/experiments/cli/*.cc)
target_sources(sightline PRIVATE ${cli_sources})
target_link_libraries(sightline PRIVATE sightline_experiments CLI11::CLI11)

if(SIGHTLINE_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cc)
  if(bench_sources)
    add_executable(sightline_bench ${bench_sources})
    target_link_libraries(sightline_bench PRIVATE sightline_experiments benchmark::benchmark_main)
  endif()
endif()

if(SIGHTLINE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test executable per module folder: tests/core -> sightline_core_tests, ...
  foreach(module core pic thc experiments)
    file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${module}/*_test.cc)
    if(test_sources)
      add_executable(sightline_${module}_tests ${test_sources})
      target_link_libraries(sightline_${module}_tests PRIVATE sightline_experiments GTest::gtest_main)
      target_compile_definitions(sightline_${module}_tests PRIVATE
        SIGHTLINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SIGHTLINE_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
      gtest_discover_tests(sightline_${module}_tests DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
  # End-to-end shell tests of the binary: fault injection, and a real single-node Slurm
  # (root and slurm-wlm needed; exit 77 = skipped unless SIGHTLINE_REQUIRE_SLURM=1).
  add_test(NAME faults COMMAND bash ${CMAKE_SOURCE_DIR}/tests/faults/faults_test.sh $<TARGET_FILE:sightline>)
  set_tests_properties(faults PROPERTIES TIMEOUT 900 LABELS shell)
  add_test(NAME slurm COMMAND bash ${CMAKE_SOURCE_DIR}/tests/slurm/slurm_test.sh $<TARGET_FILE:sightline>)
  set_tests_properties(slurm PROPERTIES TIMEOUT 900 LABELS shell SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm)
endif()

# The replay page's viewer (viewer/): three.js bundled by esbuild from the committed lock file,
# in the build tree (node_modules never lands in the sources). `sightline replay` inlines the
# bundle from the path compiled into it.
option(SIGHTLINE_BUILD_VIEWER "Bundle the replay viewer with npm (Node from Debian)" ON)
set(SIGHTLINE_VIEWER_DIR ${CMAKE_BINARY_DIR}/viewer)
set_source_files_properties(${CMAKE_SOURCE_DIR}/experiments/replay.cc PROPERTIES
  COMPILE_DEFINITIONS SIGHTLINE_VIEWER_BUNDLE="${SIGHTLINE_VIEWER_DIR}/dist/replay.js")
if(SIGHTLINE_BUILD_VIEWER)
  find_program(NPM_EXECUTABLE npm REQUIRED)
  find_program(NODE_EXECUTABLE node REQUIRED)
  file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/viewer/src/*.js)
  file(MAKE_DIRECTORY ${SIGHTLINE_VIEWER_DIR})
  add_custom_command(
    OUTPUT ${SIGHTLINE_VIEWER_DIR}/node_modules/.package-lock.json
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/viewer/package.json
            ${CMAKE_SOURCE_DIR}/viewer/package-lock.json ${SIGHTLINE_VIEWER_DIR}
    COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
    WORKING_DIRECTORY ${SIGHTLINE_VIEWER_DIR}
    DEPENDS ${CMAKE_SOURCE_DIR}/viewer/package.json ${CMAKE_SOURCE_DIR}/viewer/package-lock.json
    COMMENT "npm ci (viewer)")
  add_custom_command(
    OUTPUT ${SIGHTLINE_VIEWER_DIR}/dist/replay.js
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${SIGHTLINE_VIEWER_DIR}/src
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_SOURCE_DIR}/viewer/src ${SIGHTLINE_VIEWER_DIR}/src
    COMMAND ${NPM_EXECUTABLE} run --silent build
    WORKING_DIRECTORY ${SIGHTLINE_VIEWER_DIR}
    DEPENDS ${SIGHTLINE_VIEWER_DIR}/node_modules/.package-lock.json ${viewer_sources}
    COMMENT "esbuild: viewer bundle")
  add_custom_target(sightline_viewer ALL DEPENDS ${SIGHTLINE_VIEWER_DIR}/dist/replay.js)
  add_dependencies(sightline sightline_viewer)
  if(SIGHTLINE_BUILD_TESTS)
    # Headless Chromium opens a replay page and checks what it draws (tests/viewer).
    add_test(NAME viewer COMMAND bash ${CMAKE_SOURCE_DIR}/tests/viewer/replay_test.sh
             $<TARGET_FILE:sightline> ${SIGHTLINE_VIEWER_DIR} ${CMAKE_BINARY_DIR}/viewer-test)
    set_tests_properties(viewer PROPERTIES TIMEOUT 600 LABELS shell)
  endif()
endif()
