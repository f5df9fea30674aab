#pragma once
/// \file garment.hpp
/// Parametric garments: a front and a back panel of particles on a regular grid at the rest spacing,
/// joined along the outline seam and open where the garment is open (neck, waist, sleeve ends, legs),
/// with one texture atlas holding both panels, the true category and the true 27 characteristics of
/// [Diss Table 3.2].

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "clothsense/core/clothing.hpp"

namespace clothsense::simulation {

/// Which panel a particle belongs to.
enum class Panel : std::uint8_t { kFront = 0, kBack = 1 };

/// Base colour class of [Diss Table 3.2] (dark colored / colored / white colored).
enum class ColorClass : std::uint8_t { kWhite, kDark, kColored };
/// Surface pattern of the fabric.
enum class PatternKind : std::uint8_t { kSolid, kStriped, kPlaid, kPatterned, kDenim };

/// How a garment is built. Sizes come from the seed inside realistic per-category ranges.
struct GarmentOptions {
  double rest_spacing_m = 0.02;       ///< grid spacing of the particles [m]; coarser = fewer particles, faster
  double texture_px_per_m = 800.0;    ///< texture resolution of the atlas [px/m]
  int max_texture_side_px = 2048;     ///< the atlas is scaled down to fit this side [px]
  double size_scale = 1.0;            ///< multiplies every seeded size (1 = realistic adult sizes)
  /// Front panel's height above the back panel in the canonical pose [m]; 0 = one rest spacing (the collision
  /// distance of particle-particle cloth). For thin layers (ClothOptions::layer_thickness_m) build at that thickness.
  double layer_separation_m = 0;
  std::optional<std::string> validate() const;  ///< nullopt = valid
};

/// What the texture and outline were drawn with (for labels.json and tests).
struct GarmentAppearance {
  ColorClass color_class = ColorClass::kColored;
  PatternKind pattern = PatternKind::kSolid;
  std::array<unsigned char, 3> base_bgr{128, 128, 128};  ///< base fabric colour (BGR)
  std::string graphic_text;    ///< text printed on the front ("" = none)
  bool v_neck = false;         ///< front neckline is a V (else round, where a neck exists)
  double neck_depth_m = 0;     ///< depth of the front neck point below the neck base (top of the pattern) [m]
};

/// A garment pattern ready to simulate. Every category is a front and a back panel except `cloth`
/// (towel, washcloth), which is one layer of fabric: its front panel only, the same texture on both
/// sides (a towel has no seam to join two panels along).
///
/// Layer thickness: the front panel lies GarmentOptions::layer_separation_m above the back one, by default one
/// collision distance (= the rest spacing), which particle-particle collision needs to stop cloth passing through
/// itself; with thin layers (ClothOptions::layer_thickness_m) the garment is built at the thickness. The seams are
/// stitches of that length, so the canonical pose is at rest.
///
/// Particle i has rest_positions[i] (canonical flat pose: the pattern laid on the table centred at
/// the origin, back panel below, front panel on top, z up), pattern_xy[i] (2-D pattern
/// coordinate), uvs[i] (into `texture`) and panel[i]. Front particles come first.
struct Garment {
  core::Category category = core::Category::kCloth;
  core::Characteristics characteristics;    ///< true 27-bit vector of [Diss Table 3.2]
  std::uint64_t seed = 0;
  GarmentAppearance appearance;

  double rest_spacing_m = 0.02;                      ///< grid spacing [m]
  double width_m = 0, height_m = 0;                  ///< bounding box of the pattern [m]
  std::vector<Eigen::Vector3f> rest_positions;       ///< canonical flat pose [m], table frame
  std::vector<Eigen::Vector2f> pattern_xy;           ///< 2-D pattern coordinates [m] (x right, y up, centred)
  std::vector<Panel> panel;                          ///< per particle
  std::vector<std::array<int, 2>> grid_ij;           ///< per particle (column, row) on the pattern grid
  std::vector<std::array<int, 3>> faces;             ///< front faces CCW seen from +z, back faces CCW seen from -z
  std::vector<Eigen::Vector2f> uvs;                  ///< per particle, in [0,1], v down; front in u < 0.5, back in u >= 0.5
  std::vector<std::pair<int, int>> seams;            ///< (front particle, back particle) sewn together
  cv::Mat texture;                                   ///< CV_8UC3 BGR atlas: front panel left half, back panel right half

  /// Closed outlines of the two panels in pattern coordinates [m] (counter-clockwise).
  std::vector<Eigen::Vector2f> front_outline, back_outline;

  std::size_t particle_count() const { return rest_positions.size(); }
  /// Throws clothsense::Error when the per-particle arrays disagree in length, an index is out of
  /// range or the texture is not a CV_8UC3 image.
  void validate(const std::string& where = "garment") const;
};

/// Builds a garment of `category` whose sizes, proportions, colours, pattern and characteristics
/// are drawn from `seed`. Throws clothsense::Error on invalid options.
Garment make_garment(core::Category category, std::uint64_t seed, const GarmentOptions& options = {});

/// The characteristics that can occur on a category (the rest are always false for it).
core::Characteristics applicable_characteristics(core::Category category);

/// Short names used in labels.json.
std::string color_class_name(ColorClass c);
std::string pattern_kind_name(PatternKind p);

}  // namespace clothsense::simulation
