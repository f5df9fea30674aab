// Hanging-garment model (classification::HangingClassifier::load, CBOR). A model that loads must also classify a
// view of its image size: inconsistent content the loader lets through is a finding.
#include <opencv2/imgproc.hpp>

#include "clothsense/classification/hanging_classifier.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace cls = clothsense::classification;
  const std::string path = clothsense::fuzz::input_file(data, size, "hanging.model");
  clothsense::fuzz::expect_value_or_error([&] {
    const cls::HangingClassifier m = cls::HangingClassifier::load(path);
    const cv::Size s = m.image_size();
    if (s.width < 8 || s.height < 8 || s.area() > 256 * 256) return;  // a view is only classified at the model's size
    cv::Mat view(s, CV_8UC3, cv::Scalar(210, 205, 200));
    cv::circle(view, {s.width / 2, s.height / 2}, std::min(s.width, s.height) / 4, cv::Scalar(40, 80, 160), cv::FILLED);
    (void)m.predict_image(m.view_features(view));
  });
  return 0;
}
