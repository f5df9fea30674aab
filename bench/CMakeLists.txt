# Google Benchmark kernels (configure with -DCLOTHSENSE_BUILD_BENCH=ON; not part of the test run).
# One executable per file: bench/<name>_bench.cpp → clothsense_bench_<name>.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
set(bench_deps)
foreach(m IN LISTS CLOTHSENSE_MODULES)
  if(TARGET clothsense::${m})
    list(APPEND bench_deps clothsense::${m})
  endif()
endforeach()
foreach(src IN LISTS bench_srcs)
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_bench$" "" name ${name})
  add_executable(clothsense_bench_${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/support/process_setup.cpp)
  target_link_libraries(clothsense_bench_${name} PRIVATE ${bench_deps} benchmark::benchmark_main)
  target_compile_options(clothsense_bench_${name} PRIVATE ${CLOTHSENSE_WARNINGS})
endforeach()

# End-to-end driver (no Google Benchmark): stereo settings scored on simulated piles against the true disparity.
add_executable(clothsense_stereo_piles ${CMAKE_CURRENT_SOURCE_DIR}/stereo_piles_driver.cpp
                                       ${CMAKE_CURRENT_SOURCE_DIR}/support/process_setup.cpp)
target_link_libraries(clothsense_stereo_piles PRIVATE ${bench_deps})
target_compile_options(clothsense_stereo_piles PRIVATE ${CLOTHSENSE_WARNINGS})
