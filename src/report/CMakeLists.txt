# What a run writes for people and tools: Markdown reports with stable JSON, figures, the HTML page, statistics.
clothsense_add_module(report DEPS clothsense::core nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc Eigen3::Eigen)
