# Graph-based segmentation [Felzenszwalb04] (isolation) and graph-cut foreground segmentation with a skin
# detector (tracking).
clothsense_add_module(segmentation DEPS clothsense::core opencv_imgproc PRIVATE_DEPS opencv_ximgproc)
