// The text that `squall tiers` and `squall tiers show` print.
#include <squall/techniques/tiers.h>

#include <algorithm>
#include <array>

namespace squall::techniques {
namespace {

std::string padded(const std::string& s, size_t width) { return s + std::string(width - std::min(width, s.size()), ' '); }

}  // namespace

std::string formatResolvedTier(const ResolvedTier& tier) {
  std::string out = "tier " + tier.name;
  if (!tier.description.empty()) out += ": " + tier.description;
  out += "\nfiles: ";
  for (size_t i = 0; i < tier.files.size(); ++i) out += (i ? " inherits " : "") + tier.files[i];
  out += "\n\n";

  using Row = std::array<std::string, 4>;
  std::vector<Row> rows{{"pass.key", "value", "source", "origin"}};
  for (const auto& s : tier.settings) rows.push_back({s.name(), formatTierValue(s.value), toString(s.source), s.origin});
  std::array<size_t, 3> width{};
  for (const auto& r : rows)
    for (size_t c = 0; c < width.size(); ++c) width[c] = std::max(width[c], r[c].size());
  for (const auto& r : rows)
    out += padded(r[0], width[0] + 2) + padded(r[1], width[1] + 2) + padded(r[2], width[2] + 2) + r[3] + "\n";
  return out;
}

std::string formatTierList() {
  std::vector<TierInfo> tiers;
  size_t width = 0;
  for (const auto& name : builtinTiers()) {
    tiers.push_back(describeTier(name));
    width = std::max(width, name.size());
  }
  std::string out;
  for (const auto& t : tiers) {
    out += padded(t.name, width + 2) + t.description;
    if (!t.inherits.empty()) out += " (inherits " + t.inherits + ")";
    out += "\n";
  }
  return out;
}

}  // namespace squall::techniques
