// Integers read from JSON files that may be damaged or foreign.
//
// nlohmann's get<int>() of a value stored as a floating-point number
// converts it with static_cast, which is undefined behaviour when the value
// does not fit the integer type (fuzz_checkpoint: a log row whose generation
// was 3.3e77). JsonInteger refuses anything but a JSON integer instead.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flctune {

// v as a T; throws std::invalid_argument when v is not a JSON integer
// (signed or unsigned; its conversion to T is nlohmann's).
template <class T>
T JsonInteger(const nlohmann::json& v) {
  if (!v.is_number_integer()) throw std::invalid_argument("expected an integer, found " + v.dump().substr(0, 40));
  return v.get<T>();
}

// An array of JsonInteger<T>.
template <class T>
std::vector<T> JsonIntegers(const nlohmann::json& v) {
  if (!v.is_array()) throw std::invalid_argument("expected an array of integers");
  std::vector<T> out;
  out.reserve(v.size());
  for (const nlohmann::json& e : v) out.push_back(JsonInteger<T>(e));
  return out;
}

}  // namespace flctune
