# Hanging (silhouettes, 1-NN) and lying (L-C-S-H, SVM baseline) classification [Diss §3.3-3.6].
set(classification_deps clothsense::core)
if(TARGET clothsense::features)
  list(APPEND classification_deps clothsense::features)
endif()
clothsense_add_module(classification DEPS ${classification_deps}
  PRIVATE_DEPS clothsense_libsvm nlohmann_json::nlohmann_json)
