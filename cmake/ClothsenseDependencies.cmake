# Every third-party dependency of clothsense, found once (DESIGN.md, "Dependencies").
# The Debian packages that provide them are installed by scripts/setup.sh.
include(GNUInstallDirs)

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d ml ximgproc video)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(JPEG REQUIRED)  # libjpeg-dev (with OpenCV): JPEGs decoded with our own error manager, as PNGs
find_package(PNG REQUIRED)  # libpng-dev (with OpenCV): PNGs decoded with our own error handler, see core/image_file.cpp

# libsvm ships no CMake config: wrap it in an imported target.
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY NAMES svm REQUIRED)
if(NOT TARGET clothsense_libsvm)
  add_library(clothsense_libsvm INTERFACE)
  target_include_directories(clothsense_libsvm INTERFACE ${LIBSVM_INCLUDE_DIR})
  target_link_libraries(clothsense_libsvm INTERFACE ${LIBSVM_LIBRARY})
  install(TARGETS clothsense_libsvm EXPORT clothsenseTargets)
endif()

if(CLOTHSENSE_BUILD_APPS)
  find_package(CLI11 REQUIRED)
endif()
if(CLOTHSENSE_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(CLOTHSENSE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

set(CLOTHSENSE_WARNINGS -Wall -Wextra -Wpedantic)
