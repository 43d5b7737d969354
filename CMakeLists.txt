cmake_minimum_required(VERSION 3.25)
project(nanoservo VERSION 0.1.0 DESCRIPTION "Robust antiwindup tracking control for PZT nanostages"
        LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(FirmwareFlags)
include(TestTools)
include(CheckedTest)
enable_testing()

# The firmware core and the HAL interfaces build everywhere: on the host for simulation and
# tests, on the MCU for the images.
add_subdirectory(firmware)
add_subdirectory(hal)
if(NOT CMAKE_CROSSCOMPILING)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(tomlplusplus REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  find_program(GNUPLOT_EXECUTABLE gnuplot REQUIRED)
  include(HostFlags)
endif()

# The simulated stage's per-sample stepping code also builds for the MCU (processor-in-the-loop);
# sim/ guards its host-only parts. The shared test fixtures build for both too: the target
# images use them.
add_subdirectory(sim)
add_subdirectory(tests/testing)

if(CMAKE_CROSSCOMPILING)
  include(TargetImages)
  add_subdirectory(hal/boards)
else()
  add_subdirectory(tools)
  add_subdirectory(tests)
endif()

# The dependency order of the components, and their links (README.md, "Components").
include(ComponentOrder)
