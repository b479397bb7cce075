// Tiers: the frame's quality settings, read from TOML files at run time.
//
// The technique modules declare the keys they read in a TierSchema (frameSchema() holds those of
// the built-in modules). Each key has a pass, a name, a type (bool, int, float, or an enum of named
// choices), a range and a help text. An enum choice can also list the device capabilities it needs
// (rain drawn by "geometry-shader" needs geometryShader). That list belongs in the schema because
// it is a fact of the code that implements the choice. A tier file gives a value for every key, and
// where the value needs a capability, the fallback to use on a device that lacks it:
//
//     inherits = "current-gen"    # a built-in tier, or a path relative to this file (optional)
//     description = "..."
//     [shadow]
//     size = 4096
//     [rain]
//     draw = { value = "geometry-shader", fallback = "instanced" }
//
// There are no defaults in code. A tier that leaves out a key, counting what it inherits, is an
// error. A name with no '/' that does not end in ".toml" is a built-in tier (the files of the
// top-level tiers/ folder, embedded at build time); anything else is a path.
//
// resolveTier() reads a tier and the tiers it inherits, then applies the `--set pass.key=value`
// overrides, then puts each choice's fallback in place where the device lacks a capability the
// choice needs. Each value records where it came from:
//
//     const ResolvedTier tier = resolveTier(frameSchema(), "next-gen", {"shadow.size=1024"}, device.caps());
//     const int64_t shadowSize = tier.getInt("shadow", "size");
//     std::cout << formatResolvedTier(tier);  // pass.key, value, source, origin
//
// Every mistake throws a squall::Error that says where it is. For a tier file the message is
// `file:line: pass.key ...` (e.g. `tiers/next-gen.toml:12: shadow.size = 70000 is outside
// [256, 8192]`). For an override it is `--set pass.key: ...`.
#pragma once

#include <squall/rhi/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace squall::techniques {

// ---------------------------------------------------------------------------------------------
// The schema: what the passes read.

enum class TierType { Bool, Int, Float, Enum };
const char* toString(TierType t);  // "bool", "int", "float", "enum"

struct TierChoice {
  std::string name;                // e.g. "geometry-shader"
  std::vector<std::string> needs;  // capability names (see capabilityByName) the choice needs
};

struct TierKey {
  std::string pass;  // e.g. "shadow"
  std::string key;   // e.g. "size"
  TierType type = TierType::Bool;
  int64_t intMin = 0, intMax = 0;     // TierType::Int, inclusive
  double floatMin = 0, floatMax = 0;  // TierType::Float, inclusive
  std::vector<TierChoice> choices;    // TierType::Enum
  std::string help;

  std::string name() const { return pass + "." + key; }
  const TierChoice* choice(std::string_view name) const;  // nullptr if not a choice
};

// Declaring a key checks it: names are [a-z0-9_-] and not empty, a key is declared once, a
// range has min <= max, an enum has at least one choice and no duplicates, and every
// capability name is known. A mistake throws squall::Error naming pass.key.
class TierSchema {
 public:
  TierSchema& addBool(std::string pass, std::string key, std::string help);
  TierSchema& addInt(std::string pass, std::string key, int64_t min, int64_t max, std::string help);
  TierSchema& addFloat(std::string pass, std::string key, double min, double max, std::string help);
  TierSchema& addEnum(std::string pass, std::string key, std::vector<TierChoice> choices, std::string help);

  const std::vector<TierKey>& keys() const { return keys_; }  // in declaration order
  const TierKey* find(std::string_view pass, std::string_view key) const;  // nullptr if absent
  std::vector<std::string> passes() const;  // the passes with keys, in declaration order

 private:
  TierSchema& add(TierKey k);
  std::vector<TierKey> keys_;
};

// The keys the built-in technique modules declare (techniqueSchema(builtinTechniques()), in
// techniques/frame/registry.cpp).
const TierSchema& frameSchema();

// The Capabilities field with that name (e.g. "geometryShader"), or nullopt if there is none.
std::optional<bool> capabilityByName(const rhi::Capabilities& caps, std::string_view name);
std::vector<std::string> capabilityNames();

// ---------------------------------------------------------------------------------------------
// Resolved tiers.

using TierValue = std::variant<bool, int64_t, double, std::string>;  // by TierType's order
std::string formatTierValue(const TierValue& v);  // true, 2048, 150.0, half

enum class TierSource {
  BaseTier,  // from a tier that this one inherits
  Tier,      // from the tier asked for
  Override,  // from --set
  Fallback,  // the tier's fallback, because the device lacks what the value needs
};
const char* toString(TierSource s);  // "base tier", "tier", "override", "fallback"

struct TierSetting {
  std::string pass, key;
  TierType type = TierType::Bool;
  TierValue value;
  TierSource source = TierSource::Tier;
  // BaseTier, Tier: "file:line". Override: "--set pass.key=value". Fallback: the reason and
  // where the fallback is written, e.g. "device lacks geometryShader: geometry-shader ->
  // instanced (tiers/current-gen.toml:26)".
  std::string origin;

  std::string name() const { return pass + "." + key; }
};

struct ResolvedTier {
  std::string name;                // as asked for: "next-gen", or a path
  std::string description;         // the asked-for tier's own description (may be empty)
  std::vector<std::string> files;  // the tier's file, then each one it inherits, up to the root
  std::vector<TierSetting> settings;  // one per schema key, in schema order

  // These throw squall::Error if pass.key is not a setting or has another type.
  const TierSetting& setting(std::string_view pass, std::string_view key) const;
  bool getBool(std::string_view pass, std::string_view key) const;
  int64_t getInt(std::string_view pass, std::string_view key) const;
  double getFloat(std::string_view pass, std::string_view key) const;
  const std::string& getEnum(std::string_view pass, std::string_view key) const;
};

// Reads the tier nameOrPath and the tiers it inherits, checks every key against the schema,
// applies overrides ("pass.key=value", later ones win), and resolves the capabilities on caps.
// A value given by --set has no fallback: if the device lacks what it needs, that is an error.
ResolvedTier resolveTier(const TierSchema& schema, std::string_view nameOrPath,
                         const std::vector<std::string>& overrides, const rhi::Capabilities& caps);

// The table that `squall tiers show` prints: a heading (name, files, description), then one
// row per setting with the columns pass.key, value, source and origin.
std::string formatResolvedTier(const ResolvedTier& tier);

// ---------------------------------------------------------------------------------------------
// Listing tiers (`squall tiers`).

std::vector<std::string> builtinTiers();                // sorted: "current-gen", "next-gen"
std::string_view builtinTierText(std::string_view name);  // the embedded file; throws if unknown

struct TierInfo {
  std::string name;         // as asked for
  std::string file;         // "tiers/next-gen.toml", or the path
  std::string description;
  std::string inherits;     // as written in the file; empty for a root tier
};
// Reads only the file's description and inherits; checks no key against a schema.
TierInfo describeTier(std::string_view nameOrPath);
// One line per built-in tier: name, what it inherits, description.
std::string formatTierList();

}  // namespace squall::techniques
