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

# The Python module and the replay viewer need tools the libraries do not (pybind11; node and
# npm): each is on by default when its tools are found, and a configure line says what was left
# out. Set to ON, a missing tool is an error (scripts/setup does so), never a silent skip.
set(SIGHTLINE_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Interpreter the Python module is built for (Debian's python3, which has numpy)")
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${SIGHTLINE_PYTHON})
find_package(pybind11 2.10 CONFIG QUIET)
find_program(NPM_EXECUTABLE npm)
find_program(NODE_EXECUTABLE node)
set(python_found OFF)
set(viewer_found OFF)
if(pybind11_FOUND)
  set(python_found ON)
endif()
if(NPM_EXECUTABLE AND NODE_EXECUTABLE)
  set(viewer_found ON)
endif()
option(SIGHTLINE_BUILD_PYTHON "Build the Python module (pybind11; never under SIGHTLINE_SANITIZE or SIGHTLINE_FUZZ)"
       ${python_found})
option(SIGHTLINE_BUILD_VIEWER "Bundle the replay viewer with npm (node and npm)" ${viewer_found})
if(SIGHTLINE_SANITIZE OR SIGHTLINE_FUZZ)
  set(SIGHTLINE_BUILD_PYTHON OFF)
elseif(SIGHTLINE_BUILD_PYTHON AND NOT pybind11_FOUND)
  message(FATAL_ERROR "SIGHTLINE_BUILD_PYTHON=ON needs pybind11 for ${SIGHTLINE_PYTHON} (Debian: pybind11-dev python3-dev)")
elseif(NOT SIGHTLINE_BUILD_PYTHON)
  message(STATUS "sightline: the Python module is left out (pybind11 not found or the option off; "
                 "install pybind11-dev and configure with -DSIGHTLINE_BUILD_PYTHON=ON)")
endif()
if(SIGHTLINE_BUILD_VIEWER AND NOT viewer_found)
  message(FATAL_ERROR "SIGHTLINE_BUILD_VIEWER=ON needs node and npm (Debian: nodejs npm)")
elseif(NOT SIGHTLINE_BUILD_VIEWER)
  message(STATUS "sightline: the replay viewer is left out, so `sightline replay` cannot write pages (node or npm "
                 "not found, or the option off; install nodejs npm and configure with -DSIGHTLINE_BUILD_VIEWER=ON)")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

if(SIGHTLINE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SIGHTLINE_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()

# The flags every target of this project is built with. Set per target, so that the installed
# package leaves a consumer's own flags alone.
function(sightline_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(SIGHTLINE_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
  # Results must not depend on how the compiler contracts a*b+c: no FMA contraction across
  # statements, so the fast kernel and the scalar reference see the same arithmetic.
  target_compile_options(${target} PRIVATE -ffp-contract=off)
  # The libraries are position independent (the Python module links them); without interposition
  # GCC still inlines and calls them as it would in a plain static build.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -fno-semantic-interposition)
  endif()
  if(SIGHTLINE_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(SIGHTLINE_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                           -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# Library sightline_<folder> (sightline::<folder>) from <folder>/*.cc and, for each room given
# after the folder, <folder>/<room>/*.cc. Its headers are included as "<folder>/<name>.h" or
# "<folder>/<room>/<name>.h": in the build tree through include/<folder>/, which holds only a link
# to the source folder (so nothing else of the repository is on a consumer's include path), and
# once installed from include/sightline/ in the same layout.
function(sightline_library folder)
  set(name sightline_${folder})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.cc)
  file(GLOB headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.h)
  foreach(room ${ARGN})
    file(GLOB room_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/${room}/*.cc)
    file(GLOB room_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/${room}/*.h)
    list(APPEND sources ${room_sources})
    install(FILES ${room_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sightline/${folder}/${room})
  endforeach()
  add_library(${name} STATIC ${sources})
  add_library(sightline::${folder} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${folder} POSITION_INDEPENDENT_CODE ON)
  set(staged ${PROJECT_BINARY_DIR}/include/${folder})
  file(MAKE_DIRECTORY ${staged})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${staged}/${folder} SYMBOLIC)
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${staged}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/sightline>)
  sightline_target_options(${name})
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sightline/${folder})
endfunction()

sightline_library(core)
target_link_libraries(sightline_core PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
sightline_library(pic)
target_link_libraries(sightline_pic PUBLIC sightline_core PRIVATE TBB::tbb)
# The samplers are templates a user instantiates with a model of their own: the kernel and the
# reference agree bitwise only without FMA contraction, so users' code gets the flag too.
target_compile_options(sightline_pic INTERFACE -ffp-contract=off)
sightline_library(thc)
target_link_libraries(sightline_thc PUBLIC sightline_core)
# The harness in rooms: the closed loop, its configuration, run records, sweeps, analysis, replay
# (the binary's cli/ is its own target below).
sightline_library(experiments loop config records sweep analysis replay)
target_link_libraries(sightline_experiments PUBLIC sightline_thc sightline_pic sightline_core
                      nlohmann_json::nlohmann_json PRIVATE TBB::tbb)
target_include_directories(sightline_experiments PRIVATE ${RANDOM123_INCLUDE_DIR})

# Built-in scenarios: installed to <prefix>/share/sightline/scenarios and found there relative
# to the binary that holds the loader (core/data_dir.cc); the build tree gets the same
# layout through a link to the source folder.
set(SIGHTLINE_SCENARIO_SUBDIR ${CMAKE_INSTALL_DATADIR}/sightline/scenarios)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/sightline)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/experiments/scenarios
     ${PROJECT_BINARY_DIR}/${SIGHTLINE_SCENARIO_SUBDIR} SYMBOLIC)
set_source_files_properties(${PROJECT_SOURCE_DIR}/core/data_dir.cc PROPERTIES COMPILE_DEFINITIONS
  "SIGHTLINE_SCENARIO_SUBDIR=\"${SIGHTLINE_SCENARIO_SUBDIR}\";SIGHTLINE_INSTALLED_SCENARIO_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/sightline/scenarios\"")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/experiments/scenarios/ DESTINATION ${SIGHTLINE_SCENARIO_SUBDIR}
        FILES_MATCHING PATTERN "*.json")
# Built-in studies (experiments/analysis/study.h) sit beside the scenarios, found as their sibling folder.
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/experiments/studies
     ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/sightline/studies SYMBOLIC)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/experiments/studies/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sightline/studies
        FILES_MATCHING PATTERN "*.json")

# Every run record names the build's revision so any result can be replayed exactly.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE SIGHTLINE_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE git_result)
if(NOT git_result EQUAL 0 OR NOT SIGHTLINE_GIT_REVISION)
  set(SIGHTLINE_GIT_REVISION unknown)
else()
  # A build from a modified tree is marked: its numbers need not be the commit's.
  execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} status --porcelain --untracked-files=normal
                  OUTPUT_VARIABLE git_changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(git_changes)
    set(SIGHTLINE_GIT_REVISION ${SIGHTLINE_GIT_REVISION}-dirty)
  endif()
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/.git/logs/HEAD)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/.git/logs/HEAD)
endif()
set_source_files_properties(${PROJECT_SOURCE_DIR}/experiments/records/run_output.cc PROPERTIES
  COMPILE_DEFINITIONS SIGHTLINE_GIT_REVISION="${SIGHTLINE_GIT_REVISION}")

# The installable package: find_package(sightline CONFIG) gives sightline::core, ::pic, ::thc
# and ::experiments, finds their dependencies and sets sightline_SCENARIO_DIR.
set(SIGHTLINE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sightline)
install(TARGETS sightline_core sightline_pic sightline_thc sightline_experiments
        EXPORT sightlineTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT sightlineTargets NAMESPACE sightline:: DESTINATION ${SIGHTLINE_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sightlineConfig.cmake.in
  ${PROJECT_BINARY_DIR}/sightlineConfig.cmake INSTALL_DESTINATION ${SIGHTLINE_CMAKE_DIR}
  PATH_VARS SIGHTLINE_SCENARIO_SUBDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sightlineConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sightlineConfig.cmake ${PROJECT_BINARY_DIR}/sightlineConfigVersion.cmake
        DESTINATION ${SIGHTLINE_CMAKE_DIR})

if(SIGHTLINE_FUZZ)
  # tests/fuzz/<name>_fuzz.cc -> sightline_<name>_fuzz (libFuzzer supplies main).
  file(GLOB fuzz_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/fuzz/*_fuzz.cc)
  foreach(fuzz_source ${fuzz_sources})
    get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
    add_executable(sightline_${fuzz_name} ${fuzz_source})
    target_link_libraries(sightline_${fuzz_name} PRIVATE sightline_core)
    sightline_target_options(sightline_${fuzz_name})
    target_link_options(sightline_${fuzz_name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

add_executable(sightline experiments/cli/main.cc)
file(GLOB cli_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/experiments/cli/*.cc)
target_sources(sightline PRIVATE ${cli_sources})
find_package(SQLite3 REQUIRED)  # sightline export --sqlite (Debian: libsqlite3-dev)
target_link_libraries(sightline PRIVATE sightline_experiments CLI11::CLI11 SQLite::SQLite3)
sightline_target_options(sightline)
install(TARGETS sightline RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(SIGHTLINE_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cc)
  if(bench_sources)
    add_executable(sightline_bench ${bench_sources})
    target_link_libraries(sightline_bench PRIVATE sightline_experiments benchmark::benchmark_main)
    target_include_directories(sightline_bench PRIVATE ${RANDOM123_INCLUDE_DIR})
    sightline_target_options(sightline_bench)
  endif()
endif()

if(SIGHTLINE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(SIGHTLINE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test executable per module folder: tests/core -> sightline_core_tests, ...
  foreach(module core pic thc experiments)
    file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${module}/*_test.cc)
    if(test_sources)
      add_executable(sightline_${module}_tests ${test_sources})
      target_link_libraries(sightline_${module}_tests PRIVATE sightline_experiments GTest::gtest_main)
      # Tests reach the libraries' internal headers and tests/ itself from the repository root.
      target_include_directories(sightline_${module}_tests PRIVATE ${PROJECT_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR})
      target_compile_definitions(sightline_${module}_tests PRIVATE
        SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SIGHTLINE_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
      sightline_target_options(sightline_${module}_tests)
      gtest_discover_tests(sightline_${module}_tests DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
  # The docs: links and anchors resolve, code comments cite headings that exist, and the
  # configuration page's key table is the one `sightline config --keys` prints (tests/docs).
  add_test(NAME docs COMMAND ${SIGHTLINE_PYTHON} ${PROJECT_SOURCE_DIR}/tests/docs/check_docs.py
           ${PROJECT_SOURCE_DIR} --cli $<TARGET_FILE:sightline>)
  add_test(NAME docs_checker COMMAND ${SIGHTLINE_PYTHON} ${PROJECT_SOURCE_DIR}/tests/docs/check_docs_test.py)
  # The rooms hold: no source loose in experiments/, the analysis reaches no controller header.
  add_test(NAME layout COMMAND ${SIGHTLINE_PYTHON} ${PROJECT_SOURCE_DIR}/tests/layout/check_layout.py ${PROJECT_SOURCE_DIR})
  add_test(NAME layout_checker COMMAND ${SIGHTLINE_PYTHON} ${PROJECT_SOURCE_DIR}/tests/layout/check_layout_test.py)
  # Every example of README.md and docs/ run as written, in a scratch clone of this build
  # (tests/docs/run_examples.py): it replays runs in the viewer and installs, so it waits for the
  # viewer bundle the install test moves aside.
  if(SIGHTLINE_BUILD_VIEWER AND SIGHTLINE_BUILD_PYTHON AND TARGET sightline_bench)
    add_test(NAME docs_examples COMMAND ${SIGHTLINE_PYTHON} ${PROJECT_SOURCE_DIR}/tests/docs/run_examples.py
             ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
    set_tests_properties(docs_examples PROPERTIES TIMEOUT 1800 LABELS shell RESOURCE_LOCK viewer_bundle)
  endif()
  # End-to-end shell tests of the binary: fault injection, and a real single-node Slurm
  # (root and slurm-wlm needed; exit 77 = skipped unless SIGHTLINE_REQUIRE_SLURM=1).
  add_test(NAME faults COMMAND bash ${PROJECT_SOURCE_DIR}/tests/faults/faults_test.sh $<TARGET_FILE:sightline>)
  set_tests_properties(faults PROPERTIES TIMEOUT 900 LABELS shell)
  add_test(NAME slurm COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/slurm_test.sh $<TARGET_FILE:sightline>)
  set_tests_properties(slurm PROPERTIES TIMEOUT 900 LABELS shell SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm)
  # Installs into a temporary prefix, moves it, and builds and runs examples/consumer against it.
  # With the Python module built, the installed module is imported too.
  # The build tree's viewer bundle is moved aside meanwhile: the viewer test waits for it.
  add_test(NAME install COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install/install_test.sh
           ${PROJECT_BINARY_DIR} $<BOOL:${SIGHTLINE_BUILD_VIEWER}> "${SIGHTLINE_PYTHON_TESTED}" "${SIGHTLINE_PYTHON_INSTALL_DIR}")
  set_tests_properties(install PROPERTIES TIMEOUT 900 LABELS shell RESOURCE_LOCK viewer_bundle)
  if(TARGET sightline_bench)
    # scripts/bench on two small benchmarks: the JSON record, the compare.py table, bad input.
    add_test(NAME bench_script COMMAND bash ${PROJECT_SOURCE_DIR}/tests/bench/bench_script_test.sh ${PROJECT_BINARY_DIR})
    set_tests_properties(bench_script PROPERTIES TIMEOUT 300 LABELS shell)
  endif()
endif()

# The replay page's viewer (viewer/): three.js bundled by esbuild from the committed lock file,
# in the build tree (node_modules never lands in the sources). The bundle is copied to
# share/sightline/viewer/ in the build tree and installed there; `sightline replay` finds it
# above its binary as the scenarios are found (experiments/replay/replay.cc).
set(SIGHTLINE_VIEWER_DIR ${CMAKE_BINARY_DIR}/viewer)
set(SIGHTLINE_VIEWER_SUBDIR ${CMAKE_INSTALL_DATADIR}/sightline/viewer)
set_source_files_properties(${CMAKE_SOURCE_DIR}/experiments/replay/replay.cc PROPERTIES COMPILE_DEFINITIONS
  "SIGHTLINE_VIEWER_SUBDIR=\"${SIGHTLINE_VIEWER_SUBDIR}\";SIGHTLINE_INSTALLED_VIEWER_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/sightline/viewer\"")
if(SIGHTLINE_BUILD_VIEWER)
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
  set(viewer_bundle ${PROJECT_BINARY_DIR}/${SIGHTLINE_VIEWER_SUBDIR}/replay.js)
  add_custom_command(
    OUTPUT ${SIGHTLINE_VIEWER_DIR}/dist/replay.js ${viewer_bundle}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${SIGHTLINE_VIEWER_DIR}/src
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_SOURCE_DIR}/viewer/src ${SIGHTLINE_VIEWER_DIR}/src
    COMMAND ${NPM_EXECUTABLE} run --silent build
    COMMAND ${CMAKE_COMMAND} -E copy ${SIGHTLINE_VIEWER_DIR}/dist/replay.js ${viewer_bundle}
    WORKING_DIRECTORY ${SIGHTLINE_VIEWER_DIR}
    DEPENDS ${SIGHTLINE_VIEWER_DIR}/node_modules/.package-lock.json ${viewer_sources}
    COMMENT "esbuild: viewer bundle")
  # `replay --video` renders with these two scripts beside the bundle, and finds puppeteer-core in
  # the build tree's node_modules (or SIGHTLINE_NODE_MODULES).
  set(viewer_scripts)
  foreach(script video.mjs browser.mjs)
    set(copied ${PROJECT_BINARY_DIR}/${SIGHTLINE_VIEWER_SUBDIR}/${script})
    add_custom_command(OUTPUT ${copied}
      COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/viewer/${script} ${copied}
      DEPENDS ${CMAKE_SOURCE_DIR}/viewer/${script})
    list(APPEND viewer_scripts ${copied})
  endforeach()
  set_source_files_properties(${CMAKE_SOURCE_DIR}/experiments/replay/replay_video.cc PROPERTIES COMPILE_DEFINITIONS
    "SIGHTLINE_BUILD_NODE_MODULES=\"${SIGHTLINE_VIEWER_DIR}/node_modules\"")
  add_custom_target(sightline_viewer ALL DEPENDS ${viewer_bundle} ${viewer_scripts})
  add_dependencies(sightline sightline_viewer)
  install(FILES ${viewer_bundle} ${viewer_scripts} DESTINATION ${SIGHTLINE_VIEWER_SUBDIR})
  if(SIGHTLINE_BUILD_TESTS)
    # Headless Chromium opens a replay page and checks what it draws (tests/viewer).
    add_test(NAME viewer COMMAND bash ${CMAKE_SOURCE_DIR}/tests/viewer/replay_test.sh
             $<TARGET_FILE:sightline> ${SIGHTLINE_VIEWER_DIR} ${CMAKE_BINARY_DIR}/viewer-test)
    set_tests_properties(viewer PROPERTIES TIMEOUT 600 LABELS shell RESOURCE_LOCK viewer_bundle)
  endif()
endif()
