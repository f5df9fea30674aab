#pragma once
/// \file error.hpp
/// The one exception type of clothsense: bad input at an API boundary (see STYLE.md, "Errors").

#include <stdexcept>
#include <string>

namespace clothsense {

/// Thrown for bad input at an API boundary: an unreadable file, a size mismatch, invalid options.
/// `what()` is one line that says what was wrong and where, e.g.
/// `"depth 640x480 does not match color 320x240 in frame 17"`.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  /// `where` names the file, frame or option; the message reads "<where>: <what>".
  Error(const std::string& where, const std::string& what) : std::runtime_error(where + ": " + what) {}
};

}  // namespace clothsense
