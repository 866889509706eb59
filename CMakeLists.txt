cmake_minimum_required(VERSION 3.25)
project(actseq VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ACTSEQ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ACTSEQ_WITH_TORCH "Build the LibTorch predictor" ON)
option(ACTSEQ_WITH_SUMO "Build the libsumo simulation harness" ON)
option(ACTSEQ_BUILD_TESTS "Build the test suite" ON)
option(ACTSEQ_BUILD_BENCH "Build the benchmarks" ON)
option(ACTSEQ_FUZZ "Build libFuzzer targets (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ActseqHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(pugixml REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
# The Python module (python/, pybind11): on by default where pybind11 and Python's headers are found.
if(EXISTS /usr/bin/python3)  # Debian's, beside python3-numpy, python3-pybind11 and python3-torch
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
option(ACTSEQ_WITH_PYTHON "Build the Python module actseq (needs pybind11)" ${pybind11_FOUND})
if(ACTSEQ_WITH_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()
if(ACTSEQ_WITH_TORCH)  # here, not in predictor/: imported targets are visible only below the find_package call
  find_package(Torch REQUIRED)
endif()

if(ACTSEQ_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

# Modules, in dependency order (DESIGN.md): core <- {map, data} <- {labeler, eval, sim, predictor, render} <- the
# orchestration floor {pipeline, training, studies, replay} <- apps, one folder per target. core: errors and small
# utilities every module shares; data does not need map (samples name their map by key); render draws every picture
# (OpenCV stays inside it); pipeline needs neither SUMO nor LibTorch, training needs LibTorch, studies SUMO, replay
# SUMO (its predictor is passed in: actseq-replay gives it predictor_torch's network). A target whose engine is off
# is skipped (its folder's CMakeLists.txt says so).
foreach(module core map data render labeler eval sim predictor pipeline training studies replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(apps)
if(ACTSEQ_WITH_PYTHON)
  add_subdirectory(python)
endif()

if(ACTSEQ_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ACTSEQ_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ACTSEQ_FUZZ)
  add_subdirectory(fuzz)
endif()
