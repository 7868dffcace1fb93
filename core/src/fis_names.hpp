// The FIS vocabulary that ReadFis (fis_read.cpp) and WriteFis (fis_write.cpp)
// share: the membership function names with their parameter order, the
// norm and defuzzifier names, and the trailer comment prefix.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "flctune/core/engine.hpp"

namespace flctune::core::fis_detail {

inline constexpr const char* kTrailer = "%flctune";  // the trailer block at the end of the file

// MATLAB names first, then fuzzylite's extensions, with the permutation
// from FIS parameter order to FLL order (fll[i] = fis[order[i]]).
struct FisType {
  const char* name;
  TermKind kind;
  std::vector<int> order;  // empty: same order
};

inline const std::vector<FisType>& FisTypes() {
  static const std::vector<FisType> types = {
      {"trimf", TermKind::kTriangle, {}},          {"trapmf", TermKind::kTrapezoid, {}},
      {"gaussmf", TermKind::kGaussian, {1, 0}},    {"gauss2mf", TermKind::kGaussianProduct, {1, 0, 3, 2}},
      {"gbellmf", TermKind::kBell, {2, 0, 1}},     {"sigmf", TermKind::kSigmoid, {1, 0}},
      {"dsigmf", TermKind::kSigmoidDifference, {1, 0, 2, 3}},
      {"psigmf", TermKind::kSigmoidProduct, {1, 0, 2, 3}},
      {"smf", TermKind::kSShape, {}},              {"zmf", TermKind::kZShape, {}},
      {"pimf", TermKind::kPiShape, {}},            {"constant", TermKind::kConstant, {}},
      {"linear", TermKind::kLinear, {}},           {"rampmf", TermKind::kRamp, {}},
      {"rectmf", TermKind::kRectangle, {}},        {"cosinemf", TermKind::kCosine, {}},
      {"spikemf", TermKind::kSpike, {}},           {"concavemf", TermKind::kConcave, {}},
      {"binarymf", TermKind::kBinary, {}},         {"discretemf", TermKind::kDiscrete, {}},
  };
  return types;
}

inline const FisType* FindFisType(TermKind kind) {
  for (const auto& t : FisTypes()) {
    if (t.kind == kind) return &t;
  }
  return nullptr;
}

struct NormName {
  const char* fis;
  int value;
};

inline constexpr NormName kFisTNorms[] = {
    {"min", static_cast<int>(TNorm::kMinimum)},
    {"prod", static_cast<int>(TNorm::kAlgebraicProduct)},
    {"bounded_difference", static_cast<int>(TNorm::kBoundedDifference)},
    {"drastic_product", static_cast<int>(TNorm::kDrasticProduct)},
    {"einstein_product", static_cast<int>(TNorm::kEinsteinProduct)},
    {"hamacher_product", static_cast<int>(TNorm::kHamacherProduct)},
    {"nilpotent_minimum", static_cast<int>(TNorm::kNilpotentMinimum)},
};
inline constexpr NormName kFisSNorms[] = {
    {"max", static_cast<int>(SNorm::kMaximum)},
    {"probor", static_cast<int>(SNorm::kAlgebraicSum)},
    {"bounded_sum", static_cast<int>(SNorm::kBoundedSum)},
    {"normalized_sum", static_cast<int>(SNorm::kNormalizedSum)},
    {"drastic_sum", static_cast<int>(SNorm::kDrasticSum)},
    {"einstein_sum", static_cast<int>(SNorm::kEinsteinSum)},
    {"hamacher_sum", static_cast<int>(SNorm::kHamacherSum)},
    {"nilpotent_maximum", static_cast<int>(SNorm::kNilpotentMaximum)},
    {"sum", static_cast<int>(SNorm::kUnboundedSum)},
};
inline constexpr NormName kFisDefuzzifiers[] = {
    {"centroid", static_cast<int>(DefuzzifierKind::kCentroid)},
    {"bisector", static_cast<int>(DefuzzifierKind::kBisector)},
    {"lom", static_cast<int>(DefuzzifierKind::kLargestOfMaximum)},
    {"mom", static_cast<int>(DefuzzifierKind::kMeanOfMaximum)},
    {"som", static_cast<int>(DefuzzifierKind::kSmallestOfMaximum)},
    {"wtaver", static_cast<int>(DefuzzifierKind::kWeightedAverage)},
    {"wtsum", static_cast<int>(DefuzzifierKind::kWeightedSum)},
};

template <std::size_t N>
std::optional<int> FisLookup(const NormName (&table)[N], const std::string& name) {
  for (const auto& e : table) {
    if (name == e.fis) return e.value;
  }
  return std::nullopt;
}

template <std::size_t N>
std::string FisNameOf(const NormName (&table)[N], int value) {
  for (const auto& e : table) {
    if (e.value == value) return e.fis;
  }
  return "?";
}

}  // namespace flctune::core::fis_detail
