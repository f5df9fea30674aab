# One driver per [Diss] experiment: builds data with simulation/, runs a skill, scores it (groundtruth/), writes
# the report (report/).
clothsense_add_module(experiments DEPS clothsense::core clothsense::geometry clothsense::segmentation
                      clothsense::stereo clothsense::features clothsense::simulation clothsense::isolation
                      clothsense::classification clothsense::unfolding clothsense::tracking clothsense::report
                      clothsense::groundtruth nlohmann_json::nlohmann_json opencv_imgcodecs)
