// Numbers as text, exactly: the shortest decimal that reads back to the same
// double, and a strict reader. Every format of flctune (FLL, FIS, FCL, JSON,
// FLD, TOML) writes with FormatNumber and reads with ParseNumber, so that
// write -> read gives bit-identical engines, datasets and configs, and one
// spelling means the same number everywhere.
//
//   FormatNumber(0.1)       == "0.1"      FormatNumber(1e300) == "1e+300"
//   FormatNumber(NaN)       == "nan"      FormatNumber(+inf)  == "inf", "-inf"
//   ParseNumber("-inf")     == -inf       ParseNumber("1e400") -> nullopt (no silent inf)
//   ParseNumber("1e-400")   == 0          (underflow reads as zero, like strtod)
#pragma once

#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace flctune::base {

// Shortest round-trip representation (std::to_chars); "nan", "inf", "-inf"
// as fuzzylite writes them; -0 is written "-0".
inline std::string FormatNumber(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[64];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof(buffer), x);
  return std::string(buffer, r.ptr);
}

// The whole of `text` as a double: decimal or exponent notation with an
// optional sign; "nan", "inf", "infinity" in any case, optionally signed
// (fuzzylite also writes "-nan"). nullopt when the text is not exactly one
// number or the value does not fit a double (overflow to inf; underflow to
// a denormal or zero is accepted).
inline std::optional<double> ParseNumber(std::string_view text) {
  if (text.empty()) return std::nullopt;
  std::string_view body = text;
  bool negative = false;
  if (body.front() == '+' || body.front() == '-') {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  auto iequals = [](std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
    }
    return true;
  };
  if (iequals(body, "nan")) return std::numeric_limits<double>::quiet_NaN();
  if (iequals(body, "inf") || iequals(body, "infinity")) {
    return negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  }
  // from_chars rejects a leading '+' and does not parse "inf" spellings (done above).
  if (body.empty() || !(std::isdigit(static_cast<unsigned char>(body.front())) || body.front() == '.')) {
    return std::nullopt;
  }
  double value = 0.0;
  const std::from_chars_result r = std::from_chars(body.data(), body.data() + body.size(), value);
  if (r.ptr != body.data() + body.size()) return std::nullopt;
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow is an error; underflow (tiny numbers) reads as what strtod gives.
    if (std::fabs(value) > 1.0 || value == 0.0) {
      // libstdc++ leaves `value` unchanged on range errors; decide by exponent sign.
      const auto e = body.find_first_of("eE");
      if (e == std::string_view::npos || body.substr(e + 1).find('-') == std::string_view::npos) return std::nullopt;
      value = 0.0;
    }
  } else if (r.ec != std::errc()) {
    return std::nullopt;
  }
  return negative ? -value : value;
}

}  // namespace flctune::base
