# A project of its own that uses an installed sightline:
#   cmake --install build --prefix /opt/sightline
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/opt/sightline
#   cmake --build build-consumer && build-consumer/consumer
cmake_minimum_required(VERSION 3.25)
project(sightline_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(sightline 0.1 CONFIG REQUIRED)

add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE sightline::experiments)
# Where the package's built-in scenarios are (it can be moved: this follows it).
target_compile_definitions(consumer PRIVATE CONSUMER_SCENARIO_DIR="${sightline_SCENARIO_DIR}")
