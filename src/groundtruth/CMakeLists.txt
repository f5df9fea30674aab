# Scoring against the simulated world's ground truth, shared by the experiments and the demo: the true surface
# of a garment, the isolation cell (table, overhead rig) and its observer, the table-top observation.
clothsense_add_module(groundtruth DEPS clothsense::core clothsense::geometry clothsense::simulation clothsense::stereo
                      clothsense::isolation clothsense::unfolding Eigen3::Eigen)
