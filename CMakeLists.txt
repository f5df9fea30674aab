cmake_minimum_required(VERSION 3.25)
project(clothsense VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Perception of clothing with RGB-D and stereo sensors for laundry robots")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(ClothsenseSanitize)  # option CLOTHSENSE_SANITIZE (ASan + UBSan) and the Sanitize build type
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  if(CLOTHSENSE_SANITIZE)
    set(CMAKE_BUILD_TYPE Sanitize CACHE STRING "Build type" FORCE)
  else()
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

option(CLOTHSENSE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CLOTHSENSE_BUILD_BENCH "Build the Google Benchmark kernels" OFF)
option(CLOTHSENSE_BUILD_APPS "Build the clothsense command-line tool" ON)
option(CLOTHSENSE_BUILD_EXAMPLES "Build the library examples (examples/)" ON)
option(CLOTHSENSE_BUILD_PYTHON "Build the Python module (python/) when pybind11 is found" ON)
option(CLOTHSENSE_BUILD_FUZZ "Build the libFuzzer targets of the file readers (fuzz/; clang only)" OFF)

include(ClothsenseDependencies)
include(ClothsenseModule)
if(CLOTHSENSE_BUILD_FUZZ)
  include(${PROJECT_SOURCE_DIR}/fuzz/FuzzFlags.cmake)  # before the modules: they are built instrumented
endif()

# Modules in dependency order (arrows run downward only, see DESIGN.md).
set(CLOTHSENSE_MODULES core geometry segmentation stereo features simulation
    isolation classification unfolding tracking report groundtruth experiments demo)
foreach(m IN LISTS CLOTHSENSE_MODULES)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${m}/CMakeLists.txt)
    add_subdirectory(src/${m})
  endif()
endforeach()

if(CLOTHSENSE_BUILD_APPS)
  add_subdirectory(apps/clothsense)
endif()

if(CLOTHSENSE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(CLOTHSENSE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(CLOTHSENSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(CLOTHSENSE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(CLOTHSENSE_BUILD_FUZZ)
  enable_testing()  # also when the GoogleTest suite is off (scripts/fuzz.sh builds without it)
  add_subdirectory(fuzz)
endif()

# --- install and export -------------------------------------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/clothsense DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT clothsenseTargets NAMESPACE clothsense::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clothsense)
configure_package_config_file(cmake/clothsenseConfig.cmake.in
  ${PROJECT_BINARY_DIR}/clothsenseConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clothsense)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/clothsenseConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/clothsenseConfig.cmake
              ${PROJECT_BINARY_DIR}/clothsenseConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clothsense)
