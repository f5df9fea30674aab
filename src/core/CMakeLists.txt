clothsense_add_module(core
  DEPS opencv_core opencv_imgproc opencv_imgcodecs Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json PNG::PNG)
