// stats_json.h — `mflm stats --json`: per frame and mesh, area and area-weighted radiosity.
#pragma once
#include <string>

#include "io/radani.h"

namespace mflm {

// The JSON document of the contract (DESIGN.md section 4); `patches` adds patch_radiosity.
std::string stats_json(const Radani& r, bool patches);

}  // namespace mflm
