# One test executable per module: tests/<module>/*_test.cpp → clothsense_<module>_tests.
# Slow tests live in *_slow_test.cpp → clothsense_<module>_slow_tests, labelled "slow" and left out
# of the default run (scripts/test.sh runs `ctest -LE slow`).
# Tests on the shared real sensor frames (../shared/data) live in *_real_test.cpp → clothsense_<module>_real_tests,
# labelled "real": fast, so in the default run; `ctest -L real` runs them alone.
include(GoogleTest)

add_library(clothsense_test_support INTERFACE)
target_include_directories(clothsense_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(clothsense_test_support INTERFACE
  CLOTHSENSE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  CLOTHSENSE_TEST_TMP_DIR="${PROJECT_BINARY_DIR}/test-tmp")
if(TARGET clothsense)
  target_compile_definitions(clothsense_test_support INTERFACE CLOTHSENSE_CLI_PATH="$<TARGET_FILE:clothsense>")
endif()

function(clothsense_add_tests dir)
  cmake_parse_arguments(T "" "" "DEPS" ${ARGN})
  file(GLOB all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  file(GLOB slow CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_slow_test.cpp)
  file(GLOB real CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_real_test.cpp)
  set(fast ${all})
  foreach(other slow real)
    if(${other})
      list(REMOVE_ITEM fast ${${other}})
    endif()
  endforeach()
  foreach(kind fast slow real)
    if(NOT ${kind})
      continue()
    endif()
    set(exe clothsense_${dir}_tests)
    if(NOT kind STREQUAL "fast")
      set(exe clothsense_${dir}_${kind}_tests)
    endif()
    add_executable(${exe} ${${kind}})
    target_link_libraries(${exe} PRIVATE ${T_DEPS} clothsense_test_support GTest::gtest_main)
    # -O1: the test code itself is not what is timed (the library is built -O3); it compiles ~20 % faster.
    target_compile_options(${exe} PRIVATE ${CLOTHSENSE_WARNINGS} -O1)
    if(NOT kind STREQUAL "fast")
      gtest_discover_tests(${exe} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "${kind};${dir}" DISCOVERY_TIMEOUT 60)
    else()
      gtest_discover_tests(${exe} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "${dir}" DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endfunction()

clothsense_add_tests(core DEPS clothsense::core)
if(TARGET clothsense)
  clothsense_add_tests(apps DEPS clothsense::core)
  foreach(t clothsense_apps_tests clothsense_apps_real_tests)
    if(TARGET ${t})
      add_dependencies(${t} clothsense)
    endif()
  endforeach()
endif()

# Modules added later register their tests here, one line each.
foreach(m geometry segmentation stereo features simulation isolation classification unfolding tracking report groundtruth
         experiments demo)
  if(TARGET clothsense::${m} AND IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${m})
    clothsense_add_tests(${m} DEPS clothsense::${m})
  endif()
endforeach()

# Tests that run the CLI (apps, and the demo's in experiments) need the current binary.
if(TARGET clothsense)
  foreach(t clothsense_experiments_tests clothsense_experiments_slow_tests clothsense_demo_tests clothsense_demo_slow_tests)
    if(TARGET ${t})
      add_dependencies(${t} clothsense)
    endif()
  endforeach()
endif()

# The README's library example runs on a real Kinect-class frame (../shared/data) and says where to grasp.
if(CLOTHSENSE_BUILD_EXAMPLES AND EXISTS "${PROJECT_SOURCE_DIR}/../shared/data/open3d-rgbd")
  add_test(NAME Examples.GraspTopItemOnARealFrame
           COMMAND grasp_top_item "${PROJECT_SOURCE_DIR}/../shared/data/open3d-rgbd" 0)
  set_tests_properties(Examples.GraspTopItemOnARealFrame PROPERTIES LABELS "examples"
                       PASS_REGULAR_EXPRESSION "^(grasp at pixel \\([0-9]+, [0-9]+\\), [0-9.]+ m from the camera|no top item found)\n$")
  add_test(NAME Examples.GraspTopItemRejectsAMissingFolder COMMAND grasp_top_item "${CMAKE_BINARY_DIR}/no/such/folder")
  set_tests_properties(Examples.GraspTopItemRejectsAMissingFolder PROPERTIES LABELS "examples" WILL_FAIL TRUE)
endif()

# The demo's tests reach its private stage header (src/demo/demo_stages.hpp).
if(TARGET clothsense_demo_tests)
  target_include_directories(clothsense_demo_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/demo)
endif()
# statistics_test checks a statistic against classification's mean TPR (an oracle from another module).
if(TARGET clothsense_report_tests)
  target_link_libraries(clothsense_report_tests PRIVATE clothsense::classification)
endif()
# simd_paths_test turns the AVX2 paths off through the simulation's private header (src/simulation/simd_paths.hpp).
if(TARGET clothsense_simulation_tests)
  target_include_directories(clothsense_simulation_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/simulation)
endif()
# The pose experiment's scoring test reaches its private header (src/experiments/pose_scoring.hpp).
if(TARGET clothsense_experiments_tests)
  target_include_directories(clothsense_experiments_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/experiments)
endif()

# The Python module's pytest suite (python/tests): fast tests in the default run, the ones that simulate datasets
# labelled slow.
if(TARGET clothsense_python)
  foreach(kind fast slow)
    set(marker "not slow")
    set(labels "python")
    if(kind STREQUAL "slow")
      set(marker "slow")
      set(labels "slow;python")
    endif()
    add_test(NAME Python.${kind} COMMAND ${CLOTHSENSE_PYTHON_EXECUTABLE} -m pytest -q -m "${marker}" -p no:cacheprovider
             ${PROJECT_SOURCE_DIR}/python/tests)
    set_tests_properties(Python.${kind} PROPERTIES LABELS "${labels}"
      ENVIRONMENT "PYTHONPATH=${CLOTHSENSE_PYTHON_DIR};CLOTHSENSE_SHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data")
  endforeach()
  # The README's Python example plans a pull on a simulated folded towel.
  add_test(NAME Examples.PythonPlanPull COMMAND ${CLOTHSENSE_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/plan_pull.py
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(Examples.PythonPlanPull PROPERTIES LABELS "examples;python" ENVIRONMENT "PYTHONPATH=${CLOTHSENSE_PYTHON_DIR}"
                       PASS_REGULAR_EXPRESSION "grasp at pixel \\([0-9]+, [0-9]+\\)|nothing to pull")
  # Sanitized build: python3 is not instrumented, so the ASan runtime is preloaded to come first in the process; leak
  # checking is off there (the interpreter keeps its objects to the end; our code's leaks are caught by the C++ tests).
  if(CLOTHSENSE_SANITIZE)
    set_property(TEST Python.fast Python.slow Examples.PythonPlanPull APPEND PROPERTY ENVIRONMENT "LD_PRELOAD=${CLOTHSENSE_ASAN_RUNTIME}")
    set_property(TEST Python.fast Python.slow Examples.PythonPlanPull PROPERTY ENVIRONMENT_MODIFICATION
                 "ASAN_OPTIONS=string_append::detect_leaks=0")
  endif()
endif()
