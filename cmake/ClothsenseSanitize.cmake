# CLOTHSENSE_SANITIZE: every target of the project (library modules, CLI, tests, examples, Python module) built with
# AddressSanitizer + UndefinedBehaviorSanitizer. scripts/sanitize.sh configures build-asan/ with it and runs the default
# suite. Third-party libraries (OpenCV, Embree, libsvm: Debian packages) are not instrumented; their code inlined from
# headers (Eigen, nanoflann, OpenCV templates) is.
#
# The sanitized build defaults to the build type "Sanitize": -O1 -g1 with NDEBUG, so the checked code paths are the ones
# Release ships. -g1 (line tables) gives reports with function, file and line; full -g doubled the compile time
# (cloth_world.cpp: 39 s CPU at -O1 -g, 20 s at -O1 -g1, 19 s at -O0).
option(CLOTHSENSE_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer (see scripts/sanitize.sh)" OFF)

# project() has already made these cache entries, empty, when the build type was given as -DCMAKE_BUILD_TYPE=Sanitize:
# an empty one is filled (FORCE), one set by hand is kept.
foreach(lang C CXX)
  if(NOT CMAKE_${lang}_FLAGS_SANITIZE)
    set(CMAKE_${lang}_FLAGS_SANITIZE "-O1 -g1 -DNDEBUG" CACHE STRING "Flags of the Sanitize build type (${lang})" FORCE)
  endif()
endforeach()
mark_as_advanced(CMAKE_C_FLAGS_SANITIZE CMAKE_CXX_FLAGS_SANITIZE)

if(CLOTHSENSE_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "CLOTHSENSE_SANITIZE needs GCC or Clang (compiler: ${CMAKE_CXX_COMPILER_ID})")
  endif()
  # -fno-sanitize-recover=undefined: the first undefined behaviour ends the process with a non-zero status, so a test
  # cannot pass over it.
  set(CLOTHSENSE_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options(${CLOTHSENSE_SANITIZE_FLAGS})  # directory scope: every target defined below the top folder
  add_link_options(${CLOTHSENSE_SANITIZE_FLAGS})
  # An uninstrumented python3 loading the instrumented module needs the ASan runtime first in the process
  # (LD_PRELOAD), see the Python tests in tests/CMakeLists.txt.
  # libstdc++ too: python3 does not link it, and ASan resolves the real __cxa_throw when it starts; without it the
  # first C++ exception through the module stops the process ("CHECK failed ... real___cxa_throw").
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE stdcxx_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(CLOTHSENSE_ASAN_RUNTIME "${asan_runtime} ${stdcxx_runtime}")
  message(STATUS "clothsense: AddressSanitizer + UndefinedBehaviorSanitizer on (ASan runtime ${CLOTHSENSE_ASAN_RUNTIME})")
endif()
