# Mesh tracking of a deforming garment in RGB-D video [Diss ch. 5].
clothsense_add_module(tracking DEPS clothsense::core clothsense::geometry clothsense::segmentation opencv_features2d opencv_calib3d opencv_video Eigen3::Eigen)
