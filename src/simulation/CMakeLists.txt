# The world: cloth physics, garments, scenes, SimRobot, sensor rendering, datasets. Depends on core only.
clothsense_add_module(simulation DEPS clothsense::core opencv_imgproc opencv_imgcodecs Threads::Threads
  PRIVATE_DEPS embree nlohmann_json::nlohmann_json)
