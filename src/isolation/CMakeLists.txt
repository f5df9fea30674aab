# Isolation of the top item of a pile [Diss §3.2].
clothsense_add_module(isolation DEPS clothsense::core clothsense::geometry clothsense::segmentation clothsense::stereo opencv_imgproc nlohmann_json::nlohmann_json PRIVATE_DEPS Threads::Threads)
