clothsense_add_module(core
  DEPS opencv_core opencv_imgproc opencv_imgcodecs Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS PNG::PNG JPEG::JPEG)
