#include "helpers.h"

namespace squall::conformance {

const std::vector<Case>& cases() {
  static const std::vector<Case> list = [] {
    std::vector<Case> out;
    registerClearCases(out);
    registerRasterCases(out);
    registerDrawCases(out);
    registerComputeCases(out);
    registerSamplingCases(out);
    registerLayoutCases(out);
    registerCopyCases(out);
    registerErrorCases(out);
    registerStoreCases(out);
    registerLinePointCases(out);
    return out;
  }();
  return list;
}

const Case* findCase(std::string_view name) {
  for (const Case& c : cases())
    if (c.name == name) return &c;
  return nullptr;
}

}  // namespace squall::conformance
