# Compiler flags of the fuzz build (CLOTHSENSE_BUILD_FUZZ=ON, included before the modules): every library
# file is compiled with libFuzzer's coverage instrumentation and AddressSanitizer + UndefinedBehaviorSanitizer,
# so the targets in fuzz/ see the readers' branches and every memory error or undefined behaviour is a crash.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CLOTHSENSE_BUILD_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with CC=clang-14 CXX=clang++-14 (scripts/fuzz.sh does)")
endif()
set(CLOTHSENSE_FUZZ_SANITIZERS address,undefined)
# -O1 with line tables: fast enough to fuzz, quick to compile, readable stack traces. Assertions stay on.
add_compile_options(-fsanitize=fuzzer-no-link,${CLOTHSENSE_FUZZ_SANITIZERS} -fno-sanitize-recover=all
                    -fno-omit-frame-pointer -O1 -gline-tables-only)
add_link_options(-fsanitize=${CLOTHSENSE_FUZZ_SANITIZERS})
