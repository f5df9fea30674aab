# Examples of the library used without the CLI. Built with the project (CLOTHSENSE_BUILD_EXAMPLES), or on
# their own against an installed clothsense:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-examples
cmake_minimum_required(VERSION 3.25)
if(NOT PROJECT_NAME STREQUAL "clothsense")
  project(clothsense_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  find_package(clothsense REQUIRED)
endif()

add_executable(grasp_top_item grasp_top_item.cpp)
target_link_libraries(grasp_top_item PRIVATE clothsense::core clothsense::isolation)
