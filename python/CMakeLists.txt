# The Python module `clothsense` (pybind11): every skill and the world with NumPy arrays.
# Built when pybind11 and Python 3 with NumPy are found; the module lands in build/python/ (PYTHONPATH).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's interpreter, whose site has python3-numpy and pytest
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "clothsense: Python module off (needs pybind11-dev, python3-dev; scripts/setup.sh installs them)")
  return()
endif()

file(GLOB py_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(clothsense_python NO_EXTRAS ${py_srcs})  # NO_EXTRAS: no LTO (a slow serial link)
set_target_properties(clothsense_python PROPERTIES OUTPUT_NAME clothsense
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(clothsense_python PRIVATE
  clothsense::isolation clothsense::classification clothsense::unfolding clothsense::tracking
  clothsense::simulation clothsense::experiments nlohmann_json::nlohmann_json)
target_compile_options(clothsense_python PRIVATE ${CLOTHSENSE_WARNINGS})
set(CLOTHSENSE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)
set(CLOTHSENSE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
# `cmake --install` puts the module in the prefix's dist-packages, where Debian's python3 looks
# (/usr/local/lib/python3.11/dist-packages for the default prefix).
install(TARGETS clothsense_python
        LIBRARY DESTINATION lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
