// version.h — the mflm version written into every output.
#pragma once
namespace mflm {
inline constexpr const char* kMflmVersion = "0.3.0";
}
