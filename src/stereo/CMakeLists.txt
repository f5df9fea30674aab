# Block-matching stereo with gain matching and a left-right consistency check [Diss §3.2.2].
clothsense_add_module(stereo DEPS clothsense::core opencv_imgproc PRIVATE_DEPS opencv_calib3d nlohmann_json::nlohmann_json)
