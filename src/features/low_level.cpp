#include "clothsense/features/low_level.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "clothsense/core/atomic_file.hpp"
#include "clothsense/core/error.hpp"
#include "clothsense/core/json_number.hpp"
#include "clothsense/core/point_cloud.hpp"
#include "clothsense/core/rng.hpp"
#include "clothsense/geometry/pixel_grid.hpp"

namespace clothsense::features {

// ---------------------------------------------------------------------------------------------
// Feature sets

const char* feature_set_name(FeatureSet set) {
  switch (set) {
    case FeatureSet::kLocal: return "local";
    case FeatureSet::kGlobal: return "global";
    case FeatureSet::kLocalAndGlobal: return "local+global";
  }
  return "local+global";
}

std::optional<FeatureSet> parse_feature_set(const std::string& name) {
  for (FeatureSet s : {FeatureSet::kLocal, FeatureSet::kGlobal, FeatureSet::kLocalAndGlobal}) {
    if (name == feature_set_name(s)) return s;
  }
  return std::nullopt;
}

std::vector<int> feature_indices(FeatureSet set) {
  std::vector<int> out;
  for (const FeatureBlock& b : kLowLevelBlocks) {
    const bool keep = set == FeatureSet::kLocalAndGlobal || (set == FeatureSet::kLocal) == b.local;
    if (!keep) continue;
    for (int i = 0; i < b.size; ++i) out.push_back(b.offset + i);
  }
  return out;
}

std::vector<double> select_features(const std::vector<double>& article_vector, FeatureSet set) {
  if (article_vector.size() != static_cast<std::size_t>(kLowLevelSize)) {
    throw Error("select_features", "article vector has " + std::to_string(article_vector.size()) + " entries, expected " +
                                       std::to_string(kLowLevelSize));
  }
  std::vector<double> out;
  for (int i : feature_indices(set)) out.push_back(article_vector[static_cast<std::size_t>(i)]);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Step 1: one instance

std::optional<std::string> InstanceFeatureOptions::validate() const {
  if (auto e = line_lengths.validate()) return "line_lengths: " + *e;
  if (auto e = normals.validate()) return "normals: " + *e;
  if (auto e = tpfh.validate()) return "tpfh: " + *e;
  if (auto e = sift.validate()) return "sift: " + *e;
  if (auto e = fpfh.validate()) return "fpfh: " + *e;
  if (max_fpfh_descriptors < 0) return "max_fpfh_descriptors must be >= 0";
  if (cloud_pixel_stride < 1) return "cloud_pixel_stride must be >= 1";
  return std::nullopt;
}

InstanceFeatures compute_instance_features(const core::RgbdFrame& frame, const cv::Mat& mask,
                                           const InstanceFeatureOptions& options) {
  if (auto err = options.validate()) throw Error("InstanceFeatureOptions", *err);
  frame.validate("compute_instance_features");
  if (mask.type() != CV_8U || mask.size() != frame.color.size()) {
    throw Error("compute_instance_features", "mask must be CV_8U of the frame's size " + std::to_string(frame.color.cols) +
                                                 "x" + std::to_string(frame.color.rows));
  }
  InstanceFeatures f;
  // Global 2-D blocks [Diss §3.3.3.1, §3.3.3.2, §3.3.3.4].
  f.color_histogram = color_histogram(frame.color, mask);
  f.line_lengths = histogram_of_line_lengths(frame.color, mask, options.line_lengths);
  f.boundary = boundary_feature(mask);
  f.sift_descriptors = sift_descriptors(frame.color, mask, options.sift);
  f.tpfh.assign(kTpfhSize, 0.0);
  f.fpfh_descriptors = cv::Mat(0, kFpfhSize, CV_32F);
  if (cv::countNonZero(mask) == 0) return f;  // back_project treats an empty mask as "everything"

  // 3-D blocks: the article's cloud, its normals [geometry], TPFH and FPFH [Diss §3.3.3.3, §3.3.4.2].
  core::PointCloud cloud = core::back_project(frame.depth_m, frame.camera, cv::Mat(), mask);
  f.cloud_points = cloud.size();
  if (cloud.empty()) return f;
  // The 3-D blocks on every cloud_pixel_stride-th pixel column and row.
  const int stride = options.cloud_pixel_stride;
  if (stride > 1) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (cloud.pixels[i].x % stride == 0 && cloud.pixels[i].y % stride == 0) {
        cloud.points[kept] = cloud.points[i];
        cloud.pixels[kept++] = cloud.pixels[i];
      }
    }
    cloud.points.resize(kept);
    cloud.pixels.resize(kept);
  }
  // The cloud is organised (one point per pixel of the depth image): neighbours come from the pixel
  // grid, the same sets a kd-tree finds (geometry/pixel_grid.hpp).
  const geometry::PixelGrid grid(std::move(cloud.points), cloud.pixels, frame.camera, stride);
  const geometry::Normals normals = geometry::estimate_normals(grid, options.normals);
  f.tpfh = tpfh(grid.points(), normals, options.tpfh);
  std::vector<std::uint32_t> queries;
  const std::size_t n = grid.size();
  const std::size_t keep = static_cast<std::size_t>(options.max_fpfh_descriptors);
  if (keep > 0 && n > keep) {
    // Departure from Diss §3.3.4.2 (see InstanceFeatureOptions::max_fpfh_descriptors): an even
    // stride of the cloud's points.
    queries.resize(keep);
    for (std::size_t i = 0; i < keep; ++i) queries[i] = static_cast<std::uint32_t>(i * n / keep);
  }
  if (n > 0) f.fpfh_descriptors = compute_fpfh(grid, normals, options.fpfh, queries).descriptors;
  return f;
}

namespace {

constexpr char kInstanceMagic[8] = {'C', 'S', 'L', 'Y', 'F', 'E', 'A', 'T'};
constexpr std::uint32_t kInstanceVersion = 1;

template <typename T>
void put(std::ostream& os, const T& v) {
  os.write(reinterpret_cast<const char*>(&v), sizeof(T));  // little-endian hosts only (x86-64, arm64)
}
template <typename T>
T get(std::istream& is, const std::string& path) {
  T v{};
  if (!is.read(reinterpret_cast<char*>(&v), sizeof(T))) throw Error(path, "truncated instance-features file");
  return v;
}

void put_vector(std::ostream& os, const std::vector<double>& v) {
  put<std::uint32_t>(os, static_cast<std::uint32_t>(v.size()));
  os.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
}
std::vector<double> get_vector(std::istream& is, const std::string& path, std::size_t expected, const char* name) {
  const auto n = get<std::uint32_t>(is, path);
  if (n != expected) throw Error(path, std::string(name) + " has " + std::to_string(n) + " entries, expected " + std::to_string(expected));
  std::vector<double> v(n);
  if (!is.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(double)))) {
    throw Error(path, "truncated instance-features file");
  }
  return v;
}
void put_mat(std::ostream& os, const cv::Mat& m, int cols) {
  const cv::Mat c = m.empty() ? cv::Mat(0, cols, CV_32F) : (m.isContinuous() ? m : m.clone());
  put<std::uint32_t>(os, static_cast<std::uint32_t>(c.rows));
  put<std::uint32_t>(os, static_cast<std::uint32_t>(cols));
  if (c.rows > 0) os.write(reinterpret_cast<const char*>(c.ptr<float>(0)), static_cast<std::streamsize>(c.total() * sizeof(float)));
}
cv::Mat get_mat(std::istream& is, const std::string& path, int cols, const char* name) {
  const auto rows = get<std::uint32_t>(is, path);
  const auto c = get<std::uint32_t>(is, path);
  if (c != static_cast<std::uint32_t>(cols) || rows > (1u << 24)) throw Error(path, std::string("bad ") + name + " matrix header");
  // The bytes the header declares must be in the file before they are allocated (16 Mi rows of SIFT are 8 GB).
  const std::streampos here = is.tellg();
  is.seekg(0, std::ios::end);
  const std::streamoff left = is.tellg() - here;
  is.seekg(here);
  if (here < 0 ||
      left < static_cast<std::streamoff>(std::uint64_t{rows} * static_cast<std::uint64_t>(cols) * sizeof(float)))
    throw Error(path, std::string("truncated instance-features file: the ") + name + " matrix declares " +
                          std::to_string(rows) + " rows");
  cv::Mat m(static_cast<int>(rows), cols, CV_32F);
  if (rows > 0 && !is.read(reinterpret_cast<char*>(m.ptr<float>(0)), static_cast<std::streamsize>(m.total() * sizeof(float)))) {
    throw Error(path, "truncated instance-features file");
  }
  return m;
}

}  // namespace

void save_instance_features(const InstanceFeatures& f, const std::string& path) {
  core::write_atomically(path, [&](const std::string& tmp) {
    std::ofstream os(tmp, std::ios::binary);
    if (!os) throw Error(tmp, "cannot open for writing");
    os.write(kInstanceMagic, sizeof(kInstanceMagic));
    put<std::uint32_t>(os, kInstanceVersion);
    put<std::uint64_t>(os, static_cast<std::uint64_t>(f.cloud_points));
    put_vector(os, f.color_histogram);
    put_vector(os, f.line_lengths);
    put_vector(os, f.tpfh);
    put_vector(os, f.boundary);
    put_mat(os, f.sift_descriptors, kSiftDimension);
    put_mat(os, f.fpfh_descriptors, kFpfhSize);
    if (!os) throw Error(tmp, "write failed");
  });
}

InstanceFeatures load_instance_features(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw Error(path, "cannot open instance-features file");
  char magic[sizeof(kInstanceMagic)];
  if (!is.read(magic, sizeof(magic)) || std::memcmp(magic, kInstanceMagic, sizeof(magic)) != 0) {
    throw Error(path, "not an instance-features file");
  }
  const auto version = get<std::uint32_t>(is, path);
  if (version != kInstanceVersion) throw Error(path, "unsupported instance-features version " + std::to_string(version));
  InstanceFeatures f;
  f.cloud_points = static_cast<std::size_t>(get<std::uint64_t>(is, path));
  f.color_histogram = get_vector(is, path, kColorHistogramSize, "color_histogram");
  f.line_lengths = get_vector(is, path, kLineLengthBins, "line_lengths");
  f.tpfh = get_vector(is, path, kTpfhSize, "tpfh");
  f.boundary = get_vector(is, path, kBoundaryRadii, "boundary");
  f.sift_descriptors = get_mat(is, path, kSiftDimension, "sift");
  f.fpfh_descriptors = get_mat(is, path, kFpfhSize, "fpfh");
  return f;
}

// ---------------------------------------------------------------------------------------------
// Combining and scaling

std::vector<double> combine_histograms(const std::vector<std::vector<double>>& instance_histograms) {
  if (instance_histograms.empty()) throw Error("combine_histograms", "no instance histogram");
  const std::size_t m = instance_histograms.front().size();
  std::vector<double> c(m, 0.0);
  for (const auto& v : instance_histograms) {
    if (v.size() != m) throw Error("combine_histograms", "histograms of unequal sizes " + std::to_string(v.size()) + " and " + std::to_string(m));
    // [Diss Eq. 3.13] C_j = 1/N sum_i ( v_ij + 1/2 (v_i,j-1 + v_i,j+1) ), missing neighbours = 0.
    for (std::size_t j = 0; j < m; ++j) {
      const double left = j > 0 ? v[j - 1] : 0.0;
      const double right = j + 1 < m ? v[j + 1] : 0.0;
      c[j] += v[j] + 0.5 * (left + right);
    }
  }
  for (double& x : c) x /= static_cast<double>(instance_histograms.size());
  return c;
}

void scale_block_to_100(std::vector<double>& block) {
  // [Diss §3.3.4.4] "Each of the local and global level features are scaled from 0 -> 100 before
  // concatenation to allow for equal weighting among each type of feature": v * 100 / max(v).
  double mx = 0.0;
  for (double v : block) mx = std::max(mx, v);
  if (mx <= 0.0) return;
  for (double& v : block) v *= 100.0 / mx;
}

// ---------------------------------------------------------------------------------------------
// Step 2: codebooks and the article vector

std::optional<std::string> ArticleFeatureOptions::validate() const {
  if (auto e = sift_codebook.validate()) return "sift_codebook: " + *e;
  if (auto e = fpfh_codebook.validate()) return "fpfh_codebook: " + *e;
  if (sift_codebook.words != kBagOfWordsSize || fpfh_codebook.words != kBagOfWordsSize) {
    return "both codebooks must have " + std::to_string(kBagOfWordsSize) + " words (the 534-vector layout)";
  }
  return std::nullopt;
}

ArticleFeatureBuilder::ArticleFeatureBuilder(ArticleFeatureOptions options) : options_(std::move(options)) {
  if (auto err = options_.validate()) throw Error("ArticleFeatureOptions", *err);
}

namespace {

// The pooled descriptors of the training instances, subsampled (seeded, without replacement, in
// pooled order) to at most `max_rows` before they are copied.
cv::Mat pooled_descriptors(const std::vector<const InstanceFeatures*>& instances, bool sift, int cols, int max_rows,
                           std::uint64_t seed) {
  std::vector<const cv::Mat*> mats;
  std::size_t total = 0;
  for (const InstanceFeatures* f : instances) {
    if (!f) throw Error("ArticleFeatureBuilder::fit", "null instance");
    const cv::Mat& m = sift ? f->sift_descriptors : f->fpfh_descriptors;
    if (m.empty()) continue;
    if (m.type() != CV_32F || m.cols != cols) {
      throw Error("ArticleFeatureBuilder::fit", std::string(sift ? "SIFT" : "FPFH") + " descriptors must be CV_32F with " +
                                                    std::to_string(cols) + " columns");
    }
    mats.push_back(&m);
    total += static_cast<std::size_t>(m.rows);
  }
  std::vector<std::size_t> pick(total);
  std::iota(pick.begin(), pick.end(), std::size_t{0});
  if (max_rows > 0 && total > static_cast<std::size_t>(max_rows)) {
    core::Rng rng(core::derive_seed(seed, 0x5EED));
    rng.shuffle(pick);
    pick.resize(static_cast<std::size_t>(max_rows));
    std::sort(pick.begin(), pick.end());
  }
  cv::Mat out(static_cast<int>(pick.size()), cols, CV_32F);
  std::size_t mi = 0, base = 0;
  for (std::size_t r = 0; r < pick.size(); ++r) {
    while (pick[r] >= base + static_cast<std::size_t>(mats[mi]->rows)) {
      base += static_cast<std::size_t>(mats[mi]->rows);
      ++mi;
    }
    mats[mi]->row(static_cast<int>(pick[r] - base)).copyTo(out.row(static_cast<int>(r)));
  }
  return out;
}

std::vector<double> slice(const std::vector<double>& v, std::size_t begin, std::size_t size) {
  return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(begin), v.begin() + static_cast<std::ptrdiff_t>(begin + size));
}

// Eq. 3.13 applied within each sub-histogram of a block (sizes `parts`), concatenated.
std::vector<double> combine_parts(const std::vector<const std::vector<double>*>& blocks, const std::vector<int>& parts) {
  std::vector<double> out;
  std::size_t begin = 0;
  for (int p : parts) {
    std::vector<std::vector<double>> sub;
    for (const auto* b : blocks) sub.push_back(slice(*b, begin, static_cast<std::size_t>(p)));
    const std::vector<double> c = combine_histograms(sub);
    out.insert(out.end(), c.begin(), c.end());
    begin += static_cast<std::size_t>(p);
  }
  return out;
}

}  // namespace

void ArticleFeatureBuilder::fit(const std::vector<const InstanceFeatures*>& training_instances) {
  // Codebooks from the training instances only [Diss §3.3.4.3], so no test article shapes them.
  const cv::Mat sift = pooled_descriptors(training_instances, true, kSiftDimension,
                                          options_.sift_codebook.max_training_descriptors, options_.sift_codebook.seed);
  const cv::Mat fpfh = pooled_descriptors(training_instances, false, kFpfhSize,
                                          options_.fpfh_codebook.max_training_descriptors, options_.fpfh_codebook.seed);
  if (sift.rows < kBagOfWordsSize) {
    throw Error("ArticleFeatureBuilder::fit", std::to_string(sift.rows) + " SIFT descriptors in the training instances, need at least " +
                                                  std::to_string(kBagOfWordsSize));
  }
  if (fpfh.rows < kBagOfWordsSize) {
    throw Error("ArticleFeatureBuilder::fit", std::to_string(fpfh.rows) + " FPFH descriptors in the training instances, need at least " +
                                                  std::to_string(kBagOfWordsSize));
  }
  sift_ = Codebook::fit(sift, options_.sift_codebook);
  fpfh_ = Codebook::fit(fpfh, options_.fpfh_codebook);
}

void ArticleFeatureBuilder::fit(const std::vector<InstanceFeatures>& training_instances) {
  std::vector<const InstanceFeatures*> p;
  for (const auto& f : training_instances) p.push_back(&f);
  fit(p);
}

std::vector<double> ArticleFeatureBuilder::article_vector(const std::vector<const InstanceFeatures*>& instances) const {
  if (!fitted()) throw Error("ArticleFeatureBuilder", "article_vector before fit() or load()");
  if (instances.empty()) throw Error("ArticleFeatureBuilder", "an article needs at least one instance");
  std::vector<const std::vector<double>*> ch, hll, tp, bd;
  std::vector<std::vector<double>> sift_h, fpfh_h;
  for (const InstanceFeatures* f : instances) {
    if (!f) throw Error("ArticleFeatureBuilder", "null instance");
    auto check = [](const std::vector<double>& v, int n, const char* name) {
      if (v.size() != static_cast<std::size_t>(n)) {
        throw Error("ArticleFeatureBuilder", std::string(name) + " block has " + std::to_string(v.size()) + " entries, expected " + std::to_string(n));
      }
    };
    check(f->color_histogram, kColorHistogramSize, "color_histogram");
    check(f->line_lengths, kLineLengthBins, "line_lengths");
    check(f->tpfh, kTpfhSize, "tpfh");
    check(f->boundary, kBoundaryRadii, "boundary");
    ch.push_back(&f->color_histogram);
    hll.push_back(&f->line_lengths);
    tp.push_back(&f->tpfh);
    bd.push_back(&f->boundary);
    sift_h.push_back(sift_.histogram(f->sift_descriptors));
    fpfh_h.push_back(fpfh_.histogram(f->fpfh_descriptors));
  }
  std::vector<std::vector<double>> blocks(kLowLevelBlockCount);
  // [Diss Eq. 3.13] within each histogram (the CH's hue, saturation and value parts and the TPFH's
  // four parts separately: their end bins are not neighbours).
  blocks[kBlockColor] = combine_parts(ch, {kColorHueBins, kColorSaturationBins, kColorValueBins});
  blocks[kBlockLines] = combine_parts(hll, {kLineLengthBins});
  blocks[kBlockTpfh] = combine_parts(tp, {kTpfhAngleBins, kTpfhAngleBins, kTpfhAngleBins, kTpfhTableBins});
  // Boundary radii are not a histogram: their plain mean over the instances.
  blocks[kBlockBoundary].assign(kBoundaryRadii, 0.0);
  for (const auto* b : bd) {
    for (int k = 0; k < kBoundaryRadii; ++k) blocks[kBlockBoundary][static_cast<std::size_t>(k)] += (*b)[static_cast<std::size_t>(k)];
  }
  for (double& v : blocks[kBlockBoundary]) v /= static_cast<double>(bd.size());
  auto bag = [&](const std::vector<std::vector<double>>& h) {
    if (options_.smooth_bag_of_words) return combine_histograms(h);
    std::vector<double> mean(h.front().size(), 0.0);
    for (const auto& v : h) {
      for (std::size_t j = 0; j < v.size(); ++j) mean[j] += v[j] / static_cast<double>(h.size());
    }
    return mean;
  };
  blocks[kBlockSift] = bag(sift_h);
  blocks[kBlockFpfh] = bag(fpfh_h);
  std::vector<double> out;
  out.reserve(kLowLevelSize);
  for (int b = 0; b < kLowLevelBlockCount; ++b) {
    scale_block_to_100(blocks[static_cast<std::size_t>(b)]);  // [Diss §3.3.4.4]
    out.insert(out.end(), blocks[static_cast<std::size_t>(b)].begin(), blocks[static_cast<std::size_t>(b)].end());
  }
  return out;
}

std::vector<double> ArticleFeatureBuilder::article_vector(const std::vector<InstanceFeatures>& instances) const {
  std::vector<const InstanceFeatures*> p;
  for (const auto& f : instances) p.push_back(&f);
  return article_vector(p);
}

namespace {

constexpr const char* kBuilderFormat = "clothsense.lying_low_level_features";
constexpr int kBuilderVersion = 1;

nlohmann::json codebook_options_json(const CodebookOptions& o) {
  return {{"words", o.words}, {"max_iterations", o.max_iterations}, {"epsilon", o.epsilon}, {"attempts", o.attempts},
          {"seed", o.seed}, {"max_training_descriptors", o.max_training_descriptors}};
}
CodebookOptions codebook_options_from(const nlohmann::json& j) {
  CodebookOptions o;
  const std::string where = "ArticleFeatureBuilder";
  o.words = core::json_integer<int>(j.at("words"), where, "words");
  o.max_iterations = core::json_integer<int>(j.at("max_iterations"), where, "max_iterations");
  o.epsilon = j.at("epsilon").get<double>();
  o.attempts = core::json_integer<int>(j.at("attempts"), where, "attempts");
  o.seed = core::json_integer<std::uint64_t>(j.at("seed"), where, "seed");
  o.max_training_descriptors =
      core::json_integer<int>(j.at("max_training_descriptors"), where, "max_training_descriptors");
  return o;
}
nlohmann::json words_json(const Codebook& c) {
  std::vector<float> data;
  if (!c.empty()) data.assign(c.words().ptr<float>(0), c.words().ptr<float>(0) + c.words().total());
  return {{"rows", c.size()}, {"cols", c.dimension()}, {"data", data}};
}
Codebook words_from(const nlohmann::json& j, int expected_cols) {
  const int rows = core::json_integer<int>(j.at("rows"), "ArticleFeatureBuilder", "rows"),
            cols = core::json_integer<int>(j.at("cols"), "ArticleFeatureBuilder", "cols");
  const auto data = j.at("data").get<std::vector<float>>();
  if (rows == 0) return Codebook();
  if (rows != kBagOfWordsSize || cols != expected_cols || data.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
    throw Error("ArticleFeatureBuilder", "codebook of " + std::to_string(rows) + "x" + std::to_string(cols) + " does not fit the layout");
  }
  cv::Mat m(rows, cols, CV_32F);
  std::copy(data.begin(), data.end(), m.ptr<float>(0));
  return Codebook(m);
}

}  // namespace

std::string ArticleFeatureBuilder::to_text() const {
  nlohmann::json j;
  j["format"] = kBuilderFormat;
  j["version"] = kBuilderVersion;
  j["layout"] = nlohmann::json::array();
  for (const FeatureBlock& b : kLowLevelBlocks) {
    j["layout"].push_back({{"name", b.name}, {"offset", b.offset}, {"size", b.size}, {"local", b.local}});
  }
  j["options"] = {{"sift_codebook", codebook_options_json(options_.sift_codebook)},
                  {"fpfh_codebook", codebook_options_json(options_.fpfh_codebook)},
                  {"smooth_bag_of_words", options_.smooth_bag_of_words}};
  j["sift_words"] = words_json(sift_);
  j["fpfh_words"] = words_json(fpfh_);
  return j.dump();
}

ArticleFeatureBuilder ArticleFeatureBuilder::from_text(const std::string& text) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.at("format").get<std::string>() != kBuilderFormat) throw Error("ArticleFeatureBuilder", "not a low-level feature builder");
    if (j.at("version") != kBuilderVersion)
      throw Error("ArticleFeatureBuilder", "unsupported version " + j.at("version").dump());
    ArticleFeatureOptions o;
    o.sift_codebook = codebook_options_from(j.at("options").at("sift_codebook"));
    o.fpfh_codebook = codebook_options_from(j.at("options").at("fpfh_codebook"));
    o.smooth_bag_of_words = j.at("options").at("smooth_bag_of_words").get<bool>();
    ArticleFeatureBuilder b(o);
    b.sift_ = words_from(j.at("sift_words"), kSiftDimension);
    b.fpfh_ = words_from(j.at("fpfh_words"), kFpfhSize);
    return b;
  } catch (const nlohmann::json::exception& e) {
    throw Error("ArticleFeatureBuilder", std::string("bad text: ") + e.what());
  }
}

void ArticleFeatureBuilder::save(const std::string& path) const { core::write_text_file(path, to_text()); }

ArticleFeatureBuilder ArticleFeatureBuilder::load(const std::string& path) {
  try {
    return from_text(core::read_text_file(path));
  } catch (const Error& e) {
    throw Error(path, e.what());
  }
}

}  // namespace clothsense::features
