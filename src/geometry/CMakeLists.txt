# Point clouds, normals, kd-tree, meshes.
clothsense_add_module(geometry DEPS clothsense::core Eigen3::Eigen PRIVATE_DEPS nanoflann::nanoflann)
