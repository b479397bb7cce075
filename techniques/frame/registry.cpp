// The built-in technique modules, in frame order: the one list a new module is added to
// (docs/adding-a-technique.md). Each module defines its entry in its own folder.
#include <squall/techniques/technique.h>

namespace squall::techniques {

namespace shadow { TechniqueEntry entry(); }
namespace gbuffer { TechniqueEntry entry(); }
namespace lighting { TechniqueEntry entry(); }
namespace rain { TechniqueEntry entry(); }
namespace tonemap { TechniqueEntry entry(); }

std::span<const TechniqueEntry> builtinTechniques() {
  static const TechniqueEntry list[] = {shadow::entry(), gbuffer::entry(), lighting::entry(), rain::entry(),
                                        tonemap::entry()};
  return list;
}

TierSchema techniqueSchema(std::span<const TechniqueEntry> techniques) {
  TierSchema s;
  for (const TechniqueEntry& e : techniques) e.declareKeys(s);
  return s;
}

// Every key declared by a built-in module must also be given by tiers/current-gen.toml, the
// root tier: there are no defaults in code.
const TierSchema& frameSchema() {
  static const TierSchema schema = techniqueSchema(builtinTechniques());
  return schema;
}

}  // namespace squall::techniques
