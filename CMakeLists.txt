cmake_minimum_required(VERSION 3.20)
project(loosepack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LOOSEPACK_BUILD_TESTS "Build the Catch2 test suite" ON)
option(LOOSEPACK_BUILD_BENCHMARKS "Build the Google Benchmark drivers" ON)
option(LOOSEPACK_BUILD_PYTHON "Build the Python module (needs pybind11 and the Python headers)" ON)
# libFuzzer ships with clang only; the CMakePresets.json preset asan builds the targets.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  option(LOOSEPACK_FUZZ "Build the libFuzzer targets of the input readers (tests/fuzz)" ON)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED)  # threads for the force loop and the vector work (core/parallel.hpp)
find_package(spectra REQUIRED)  # header-only shift-invert Lanczos for the rigidity analysis

# SuiteSparse 5 ships no CMake package on Debian 12: find its libraries directly.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SPQR_LIBRARY spqr REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)

add_library(loosepack_core
  src/core/packing.cpp
  src/core/parallel.cpp
  src/core/memory_limit.cpp
  src/core/size_distribution.cpp
  src/neighbor/verlet_list.cpp
  src/energy/system.cpp
  src/energy/energy_anchor.cpp
  src/energy/incremental_hessian.cpp
  src/analysis/rattlers.cpp
  src/analysis/contact_statistics.cpp
  src/analysis/force_distributions.cpp
  src/minimise/minimisers.cpp
  src/minimise/newton.cpp
  src/minimise/frictional.cpp
  src/md/granular_md.cpp
  src/bench/scene.cpp
  src/bench/run.cpp
  src/bench/suite.cpp
  src/bench/csv.cpp
  src/bench/plan.cpp
  src/bench/record.cpp
  src/io/state_json.cpp
  src/io/xyz.cpp
  src/io/xyz_reader.cpp
  src/io/lammps_data.cpp
  src/io/lammps_dump.cpp
  src/io/state_files.cpp
  src/protocol/decompression.cpp
  src/protocol/jamming_point.cpp
  src/protocol/checkpoint.cpp
  src/protocol/run_outputs.cpp
  src/protocol/relax_state.cpp
  src/protocol/shear.cpp
  src/protocol/target_pressure.cpp
  src/io/packing_output.cpp
  src/rigidity/suitesparse.cpp
  src/rigidity/network.cpp
  src/rigidity/hessian.cpp
  src/rigidity/compatibility.cpp
  src/rigidity/spectrum.cpp
  src/rigidity/analyse.cpp
  src/rigidity/moduli.cpp
  src/sweep/plan.cpp
  src/sweep/process_pool.cpp
  src/sweep/machine.cpp
  src/sweep/aggregate.cpp
)
# The version and git commit every result file records (loosepack/build_info.hpp).
set(LOOSEPACK_BUILD_INFO ${CMAKE_BINARY_DIR}/generated/loosepack/build_info.hpp)
add_custom_target(build_info ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${LOOSEPACK_BUILD_INFO} -P ${CMAKE_SOURCE_DIR}/cmake/write_build_info.cmake
  BYPRODUCTS ${LOOSEPACK_BUILD_INFO}
  COMMENT "build info")
add_dependencies(loosepack_core build_info)
target_include_directories(loosepack_core PUBLIC include ${CMAKE_BINARY_DIR}/generated
  PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(loosepack_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX NLopt::nlopt nlohmann_json::nlohmann_json fmt::fmt
  ${SPQR_LIBRARY} ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
target_link_libraries(loosepack_core PRIVATE Spectra::Spectra)
# Eigen's own OpenMP products would split sums by the thread count.
target_compile_definitions(loosepack_core PUBLIC EIGEN_DONT_PARALLELIZE)

# The Python module (python/): Debian's interpreter and pybind11; skipped when either is missing.
set(LOOSEPACK_PYTHON_MODULE OFF)
if(LOOSEPACK_BUILD_PYTHON)
  if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(LOOSEPACK_PYTHON_MODULE ON)
    # The static core goes into the shared extension module.
    set_target_properties(loosepack_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 or the Python headers not found: the Python module is skipped "
                   "(scripts/setup.sh installs pybind11-dev and python3-dev)")
  endif()
endif()

add_executable(loosepack
  src/cli/main.cpp
  src/cli/decompress.cpp
  src/cli/minimise.cpp
  src/cli/export.cpp
  src/cli/convert.cpp
  src/cli/random.cpp
  src/cli/analyse.cpp
  src/cli/shear.cpp
  src/cli/compress.cpp
  src/cli/bench.cpp
  src/cli/sweep.cpp
  src/cli/aggregate.cpp
  src/cli/figures.cpp
  src/cli/validators.cpp
  src/cli/size_options.cpp
  src/cli/run_folder.cpp
  src/cli/resumed_run.cpp
)
target_link_libraries(loosepack PRIVATE loosepack_core CLI11::CLI11)
target_compile_definitions(loosepack PRIVATE LOOSEPACK_SCENES_DIR="${PROJECT_SOURCE_DIR}/data/scenes"
  LOOSEPACK_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/benchmarks/plot_bench.py"
  LOOSEPACK_SWEEP_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/benchmarks/plot_sweep.py")

if(LOOSEPACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(LOOSEPACK_FUZZ)
    add_subdirectory(tests/fuzz)
  endif()
endif()

if(LOOSEPACK_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(benchmarks)
  endif()
endif()
