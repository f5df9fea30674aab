# Hanging (silhouettes, 1-NN) and lying (L-C-S-H, SVM baseline) classification [Diss §3.3-3.6].
clothsense_add_module(classification DEPS clothsense::core clothsense::features
  PRIVATE_DEPS clothsense_libsvm nlohmann_json::nlohmann_json)
