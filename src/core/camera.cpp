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
  if (!(std::isfinite(fx) && fx > 0)) return bad("fx", fx, "positive");
  if (!(std::isfinite(fy) && fy > 0)) return bad("fy", fy, "positive");
  if (!std::isfinite(cx)) return bad("cx", cx, "finite");
  if (!std::isfinite(cy)) return bad("cy", cy, "finite");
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
