#include "clothsense/core/camera.hpp"

#include <cmath>
#include <sstream>

namespace clothsense::core {

std::optional<std::string> Camera::validate() const {
  auto bad = [](const char* name, double v, const char* rule) {
    std::ostringstream s;
    s << name << " must be " << rule << ", got " << v;
    return std::optional<std::string>(s.str());
  };
  // Focal lengths of real cameras lie far inside [1, 1e6] px; 1e-300 made every back-projected point infinite.
  if (!(fx >= 1 && fx <= 1e6)) return bad("fx", fx, "in [1, 1e6] px");
  if (!(fy >= 1 && fy <= 1e6)) return bad("fy", fy, "in [1, 1e6] px");
  if (!(std::abs(cx) <= 1e6)) return bad("cx", cx, "finite, in [-1e6, 1e6] px");
  if (!(std::abs(cy) <= 1e6)) return bad("cy", cy, "finite, in [-1e6, 1e6] px");
  if (width <= 0) return bad("width", width, "positive");
  if (height <= 0) return bad("height", height, "positive");
  return std::nullopt;
}

Camera Camera::scaled(double factor) const {
  Camera c = *this;
  c.fx = fx * factor;
  c.fy = fy * factor;
  // Pixel centres: x' + 0.5 = factor * (x + 0.5).
  c.cx = (cx + 0.5) * factor - 0.5;
  c.cy = (cy + 0.5) * factor - 0.5;
  c.width = static_cast<int>(std::lround(width * factor));
  c.height = static_cast<int>(std::lround(height * factor));
  return c;
}

bool operator==(const Camera& a, const Camera& b) {
  return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.width == b.width && a.height == b.height;
}

}  // namespace clothsense::core
