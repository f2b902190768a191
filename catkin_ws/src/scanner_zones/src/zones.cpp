#include "scanner_zones/zones.h"

#include <algorithm>

namespace scanner_zones
{

bool ZoneBank::appliesTo(bool any_door_open, const std::string& phase) const
{
  if (doors == Doors::Closed && any_door_open)
    return false;
  if (doors == Doors::Open && !any_door_open)
    return false;
  return phases.empty() || std::find(phases.begin(), phases.end(), phase) != phases.end();
}

const ZoneBank* ZoneConfig::select(bool any_door_open, const std::string& phase) const
{
  for (const ZoneBank& bank : banks)
    if (bank.appliesTo(any_door_open, phase))
      return &bank;
  return nullptr;
}

}  // namespace scanner_zones
