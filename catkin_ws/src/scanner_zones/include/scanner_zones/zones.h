// Zone banks (paper section 4.2, after the KEYENCE SZ family): each bank is one protective zone and
// any number of warning zones, fixed in the cell frame; which bank is active follows the cell's
// state (the doors, the working phase). Also the cabin itself, to say who is inside.
#pragma once

#include <string>
#include <vector>

#include "scanner_zones/geometry.h"

namespace scanner_zones
{

struct WarningZone
{
  std::string name;
  Region region;
};

struct ZoneBank
{
  enum class Doors
  {
    Any,     ///< whatever the doors
    Closed,  ///< only with every door closed
    Open,    ///< only with a door open
  };
  std::string name;
  std::vector<std::string> phases;  ///< the working phases it is for (SO, QA, AF, FP, MF); empty: any, also unknown
  Doors doors = Doors::Any;
  Region protective;
  std::vector<WarningZone> warnings;

  bool appliesTo(bool any_door_open, const std::string& phase) const;
};

struct ZoneConfig
{
  Region cabin;  ///< the cabin's interior (cell frame)
  std::vector<ZoneBank> banks;

  /// The first bank that applies, or nullptr when none does.
  const ZoneBank* select(bool any_door_open, const std::string& phase) const;
};

}  // namespace scanner_zones
