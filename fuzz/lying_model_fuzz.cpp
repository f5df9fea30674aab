// Lying-garment model (classification::LcshModel::load: L-C-S-H, its SVMs, the baseline SVM and the feature
// builder). A model that loads must also predict: inconsistent content the loader lets through is a finding.
#include <Eigen/Core>

#include "clothsense/classification/lcsh_model.hpp"
#include "clothsense/features/low_level.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace cls = clothsense::classification;
  const std::string path = clothsense::fuzz::input_file(data, size, "lying.model.json");
  clothsense::fuzz::expect_value_or_error([&] {
    const cls::LcshModel m = cls::LcshModel::load(path);
    (void)m.predict(Eigen::VectorXd::Constant(clothsense::features::kLowLevelSize, 0.5));
  });
  return 0;
}
