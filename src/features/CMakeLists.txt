# Image and point-cloud features: silhouettes, Hausdorff, CH, HLL, TPFH, boundary, SIFT, FPFH, bag of words.
clothsense_add_module(features DEPS clothsense::core clothsense::geometry opencv_imgproc opencv_features2d
  PRIVATE_DEPS nanoflann::nanoflann nlohmann_json::nlohmann_json)
# FPFH's pair loop takes square roots: without errno to set, std::sqrt is one instruction the compiler can vectorise
# (the same IEEE results).
set_source_files_properties(fpfh.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
