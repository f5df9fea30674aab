# `clothsense demo`: the whole pipeline of [Diss Fig. 1.1] on one simulated pile, one HTML page. Its stages
# (demo_stages.hpp) are private to this folder.
clothsense_add_module(demo DEPS clothsense::core clothsense::geometry clothsense::segmentation clothsense::stereo
                      clothsense::features clothsense::simulation clothsense::isolation clothsense::classification
                      clothsense::unfolding clothsense::tracking clothsense::report clothsense::groundtruth
                      nlohmann_json::nlohmann_json opencv_imgcodecs)
