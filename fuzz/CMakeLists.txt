# libFuzzer targets, one per file reader: fuzz/<name>_fuzz.cpp -> clothsense_fuzz_<name> (docs/reliability.md).
# Built only with CLOTHSENSE_BUILD_FUZZ=ON under clang (FuzzFlags.cmake); never part of the default build.
# `ctest -L fuzz` runs each target for CLOTHSENSE_FUZZ_SECONDS on its seed corpus.
set(CLOTHSENSE_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz target runs under ctest -L fuzz")
set(CLOTHSENSE_FUZZ_CORPUS_DIR ${PROJECT_BINARY_DIR}/fuzz-corpus CACHE PATH
    "Working corpora, one folder per target (seeded by clothsense_fuzz_seeds, grown by the fuzzers)")

# Per target: name, the modules whose readers it calls (comma-separated), its dictionary in dict/ (- = none).
set(fuzz_targets
  camera_json clothsense::core json
  frame_folder clothsense::core json
  image clothsense::core,clothsense::unfolding -
  ply clothsense::core ply
  dataset_index clothsense::core json
  stereo_calibration clothsense::stereo json
  hanging_model clothsense::classification hanging_model
  lying_model clothsense::classification lying_model
  instance_features clothsense::features -)

add_custom_target(clothsense_fuzz)
list(LENGTH fuzz_targets n)
math(EXPR last "${n} - 1")
foreach(i RANGE 0 ${last} 3)
  math(EXPR i_deps "${i} + 1")
  math(EXPR i_dict "${i} + 2")
  list(GET fuzz_targets ${i} name)
  list(GET fuzz_targets ${i_deps} deps)
  list(GET fuzz_targets ${i_dict} dict)
  string(REPLACE "," ";" deps ${deps})
  set(exe clothsense_fuzz_${name})
  add_executable(${exe} ${name}_fuzz.cpp fuzz_input.hpp)
  target_link_libraries(${exe} PRIVATE ${deps})
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  target_compile_options(${exe} PRIVATE ${CLOTHSENSE_WARNINGS})
  add_dependencies(clothsense_fuzz ${exe})

  set(corpus ${CLOTHSENSE_FUZZ_CORPUS_DIR}/${name})
  set(args -max_total_time=${CLOTHSENSE_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10 -jobs=1 -workers=1
      -print_final_stats=1 -artifact_prefix=${PROJECT_BINARY_DIR}/fuzz-artifacts/${name}-)
  if(NOT dict STREQUAL "-")
    list(APPEND args -dict=${CMAKE_CURRENT_SOURCE_DIR}/dict/${dict}.dict)
  endif()
  # The corpus folder is the working corpus: new inputs that reach new code are added to it.
  file(MAKE_DIRECTORY ${corpus} ${PROJECT_BINARY_DIR}/fuzz-artifacts)
  add_test(NAME Fuzz.${name} COMMAND $<TARGET_FILE:${exe}> ${args} ${corpus})
  math(EXPR timeout "${CLOTHSENSE_FUZZ_SECONDS} + 120")
  set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout} RUN_SERIAL TRUE
                       FIXTURES_REQUIRED clothsense_fuzz_seeds)
endforeach()

# The seed writer (scripts/fuzz.sh runs it into CLOTHSENSE_FUZZ_CORPUS_DIR): an ordinary program on the same
# instrumented libraries, so the sanitizers watch the writers too.
add_executable(clothsense_fuzz_seeds make_seeds.cpp)
target_link_libraries(clothsense_fuzz_seeds PRIVATE clothsense::core clothsense::stereo clothsense::unfolding
                      clothsense::classification)
target_compile_options(clothsense_fuzz_seeds PRIVATE ${CLOTHSENSE_WARNINGS})
add_dependencies(clothsense_fuzz clothsense_fuzz_seeds)
add_test(NAME Fuzz.seeds COMMAND clothsense_fuzz_seeds ${CLOTHSENSE_FUZZ_CORPUS_DIR} ${PROJECT_SOURCE_DIR}/../shared/data)
set_tests_properties(Fuzz.seeds PROPERTIES LABELS fuzz FIXTURES_SETUP clothsense_fuzz_seeds)
