// stats_json.h — `mflm stats --json`: per frame and mesh, area and area-weighted radiosity.
#pragma once
#include <string>

#include "io/radani.h"

namespace mflm {

// The JSON document `mflm stats --json` prints (README, "stats"); `patches` adds patch_radiosity.
std::string stats_json(const RadiosityAnimation& r, bool patches);

}  // namespace mflm
