find_package(Catch2 2 REQUIRED)
include(Catch)

add_executable(loosepack_tests
  test_main.cpp
  test_packing.cpp
  test_forces.cpp
  test_neighbor_list.cpp
  test_rattlers.cpp
  test_minimisers.cpp
  test_state_io.cpp
  test_file_formats.cpp
  test_jamming_fit.cpp
  test_validation.cpp
  test_rigidity_hessian.cpp
  test_rigidity_structures.cpp
  test_rigidity_jammed.cpp
  test_rigidity_frictional.cpp
  test_rigidity_spectrum.cpp
  test_friction.cpp
  test_friction_protocol.cpp
  test_incremental_potential.cpp
  test_granular_md.cpp
  test_bench_newton.cpp
  test_bench_suite.cpp
  test_bench_record.cpp
  test_sweep.cpp
  test_memory_limit.cpp
  test_size_distribution.cpp
  test_threads.cpp
  test_internal_order.cpp
  test_moduli.cpp
  test_decompression_moduli.cpp
  test_lees_edwards.cpp
  test_shear.cpp
  test_target_pressure.cpp
)
target_link_libraries(loosepack_tests PRIVATE loosepack_core Catch2::Catch2)
# Catch2's runner: its header-only implementation takes a sanitized -O2 build 90 s to
# compile and 29 s at -O0, and the tests spend next to no time in it.
set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS -O0 SKIP_UNITY_BUILD_INCLUSION ON)
target_compile_definitions(loosepack_tests PRIVATE LOOSEPACK_SCENES_DIR="${PROJECT_SOURCE_DIR}/data/scenes")
catch_discover_tests(loosepack_tests TEST_SPEC "~[validation]" PROPERTIES LABELS fast)
# COST: on a fresh build (no timings yet) ctest starts the longest tests first, so that none
# of them is left running alone at the end.
catch_discover_tests(loosepack_tests TEST_SPEC "[validation]" TEST_PREFIX "validation: "
                     PROPERTIES LABELS validation TIMEOUT 1800 COST 1000)

add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:loosepack>
         ${PROJECT_SOURCE_DIR}/data/scenes)
set_tests_properties(cli PROPERTIES LABELS fast TIMEOUT 600)

add_test(NAME cli_friction COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_friction_test.sh $<TARGET_FILE:loosepack>)
set_tests_properties(cli_friction PROPERTIES LABELS fast TIMEOUT 600 COST 100)

add_test(NAME cli_bench COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bench_test.sh $<TARGET_FILE:loosepack>)
set_tests_properties(cli_bench PROPERTIES LABELS fast TIMEOUT 600 COST 100)

add_test(NAME cli_bench_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bench_resume_test.sh $<TARGET_FILE:loosepack>)
set_tests_properties(cli_bench_resume PROPERTIES LABELS fast TIMEOUT 300)

add_test(NAME cli_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input_test.sh $<TARGET_FILE:loosepack>)
set_tests_properties(cli_bad_input PROPERTIES LABELS fast TIMEOUT 300)

add_test(NAME cli_shear COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_shear_test.sh $<TARGET_FILE:loosepack>
         ${PROJECT_SOURCE_DIR}/data/scenes)
set_tests_properties(cli_shear PROPERTIES LABELS fast TIMEOUT 300 COST 50)

add_test(NAME cli_compress COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_compress_test.sh $<TARGET_FILE:loosepack>)
set_tests_properties(cli_compress PROPERTIES LABELS fast TIMEOUT 300 COST 50)

add_test(NAME cli_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_resume_test.sh $<TARGET_FILE:loosepack>)
set_tests_properties(cli_resume PROPERTIES LABELS fast TIMEOUT 300 COST 100)

# LAMMPS reads loosepack's data files to the same energy and pressure, and its own write back
# (skipped when lmp is not installed).
add_test(NAME cli_lammps COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_lammps_test.sh $<TARGET_FILE:loosepack>
         ${PROJECT_SOURCE_DIR}/data/scenes)
set_tests_properties(cli_lammps PROPERTIES LABELS fast TIMEOUT 300)

add_test(NAME cli_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep_test.sh $<TARGET_FILE:loosepack>)
set_tests_properties(cli_sweep PROPERTIES LABELS fast TIMEOUT 600 COST 100)

# The documentation: every relative link resolves, and every `sh runnable` block of
# README.md and docs/ runs as written (small sizes, seconds each).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs_links COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_docs.py links)
set_tests_properties(docs_links PROPERTIES LABELS fast TIMEOUT 60)
add_test(NAME docs_runnable COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_docs.py run
         --loosepack $<TARGET_FILE:loosepack>)
set_tests_properties(docs_runnable PROPERTIES LABELS docs TIMEOUT 900 COST 100)
add_test(NAME docs_checker COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_check_test.sh $<TARGET_FILE:loosepack>)
set_tests_properties(docs_checker PROPERTIES LABELS fast TIMEOUT 60)

# The Python module against the CLI (tests/python/test_module.py), on the built package rather
# than the installed one; disabled (not failed) when the module was not built or pytest is missing.
if(LOOSEPACK_PYTHON_MODULE)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE LOOSEPACK_NO_PYTEST
                  OUTPUT_QUIET ERROR_QUIET)
endif()
if(LOOSEPACK_PYTHON_MODULE AND LOOSEPACK_NO_PYTEST EQUAL 0)
  add_test(NAME python_module
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${LOOSEPACK_PYTHON_DIR} LOOSEPACK_BIN=$<TARGET_FILE:loosepack>
                   ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
else()
  add_test(NAME python_module COMMAND ${CMAKE_COMMAND} -E echo "the Python module or pytest is missing")
  set_tests_properties(python_module PROPERTIES DISABLED ON)
endif()
set_tests_properties(python_module PROPERTIES LABELS fast TIMEOUT 300)
