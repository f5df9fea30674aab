# Two-phase unfolding from a height image [Diss ch. 4].
clothsense_add_module(unfolding DEPS clothsense::core clothsense::geometry opencv_imgproc opencv_imgcodecs)
