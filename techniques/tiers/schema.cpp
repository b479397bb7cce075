// The tier schema: the keys that passes declare, and the device capabilities their choices need.
#include <squall/techniques/tiers.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <utility>

namespace squall::techniques {
namespace {

// Tier files name the capabilities as rhi::Capabilities' fields (squall/rhi/capabilities.inc).
constexpr const auto& kCapabilityFields = rhi::kCapabilityFields;

bool validName(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

const char* toString(TierType t) {
  switch (t) {
    case TierType::Bool: return "bool";
    case TierType::Int: return "int";
    case TierType::Float: return "float";
    case TierType::Enum: return "enum";
  }
  return "?";
}

const char* toString(TierSource s) {
  switch (s) {
    case TierSource::BaseTier: return "base tier";
    case TierSource::Tier: return "tier";
    case TierSource::Override: return "override";
    case TierSource::Fallback: return "fallback";
  }
  return "?";
}

std::string formatTierValue(const TierValue& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const int64_t* i = std::get_if<int64_t>(&v)) return std::to_string(*i);
  if (const double* d = std::get_if<double>(&v)) {
    // The shortest text that reads back as the same double, with ".0" so it still reads as a float.
    std::array<char, 64> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), *d);
    std::string s(buf.data(), r.ptr);
    if (std::isfinite(*d) && s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }
  return std::get<std::string>(v);
}

std::optional<bool> capabilityByName(const rhi::Capabilities& caps, std::string_view name) {
  for (const auto& f : kCapabilityFields)
    if (f.name == name) return caps.*f.field;
  return std::nullopt;
}

std::vector<std::string> capabilityNames() {
  std::vector<std::string> names;
  for (const auto& f : kCapabilityFields) names.emplace_back(f.name);
  return names;
}

const TierChoice* TierKey::choice(std::string_view name) const {
  for (const auto& c : choices)
    if (c.name == name) return &c;
  return nullptr;
}

TierSchema& TierSchema::addBool(std::string pass, std::string key, std::string help) {
  return add({.pass = std::move(pass), .key = std::move(key), .type = TierType::Bool, .help = std::move(help)});
}

TierSchema& TierSchema::addInt(std::string pass, std::string key, int64_t min, int64_t max, std::string help) {
  return add({.pass = std::move(pass), .key = std::move(key), .type = TierType::Int, .intMin = min, .intMax = max,
              .help = std::move(help)});
}

TierSchema& TierSchema::addFloat(std::string pass, std::string key, double min, double max, std::string help) {
  return add({.pass = std::move(pass), .key = std::move(key), .type = TierType::Float, .floatMin = min,
              .floatMax = max, .help = std::move(help)});
}

TierSchema& TierSchema::addEnum(std::string pass, std::string key, std::vector<TierChoice> choices, std::string help) {
  return add({.pass = std::move(pass), .key = std::move(key), .type = TierType::Enum, .choices = std::move(choices),
              .help = std::move(help)});
}

TierSchema& TierSchema::add(TierKey k) {
  const std::string what = "tier schema: " + k.name();
  if (!validName(k.pass) || !validName(k.key))
    throw Error(what + ": pass and key names are lower-case letters, digits, '_' and '-'");
  if (find(k.pass, k.key)) throw Error(what + " is declared twice");
  if (k.type == TierType::Int && k.intMin > k.intMax) throw Error(what + ": the range's min is above its max");
  if (k.type == TierType::Float && !(std::isfinite(k.floatMin) && std::isfinite(k.floatMax) && k.floatMin <= k.floatMax))
    throw Error(what + ": the range must be finite with min <= max");
  if (k.type == TierType::Enum && k.choices.empty()) throw Error(what + ": an enum needs at least one choice");
  if (k.type != TierType::Enum && !k.choices.empty()) throw Error(what + ": only an enum has choices");
  for (size_t i = 0; i < k.choices.size(); ++i) {
    const TierChoice& c = k.choices[i];
    if (!validName(c.name)) throw Error(what + ": choice \"" + c.name + "\" is not a valid name");
    for (size_t j = 0; j < i; ++j)
      if (k.choices[j].name == c.name) throw Error(what + ": choice \"" + c.name + "\" is declared twice");
    for (const auto& need : c.needs)
      if (!capabilityByName(rhi::Capabilities{}, need))
        throw Error(what + ": choice \"" + c.name + "\" needs \"" + need + "\", which is no capability (known: " +
                    joined(capabilityNames()) + ")");
  }
  keys_.push_back(std::move(k));
  return *this;
}

const TierKey* TierSchema::find(std::string_view pass, std::string_view key) const {
  for (const auto& k : keys_)
    if (k.pass == pass && k.key == key) return &k;
  return nullptr;
}

std::vector<std::string> TierSchema::passes() const {
  std::vector<std::string> out;
  for (const auto& k : keys_)
    if (std::find(out.begin(), out.end(), k.pass) == out.end()) out.push_back(k.pass);
  return out;
}

}  // namespace squall::techniques
