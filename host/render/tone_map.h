// tone_map.h — one exposure for a whole sequence, a filmic curve and sRGB encoding for PNG.
#pragma once
#include <cstdint>
#include <vector>

#include "animation/radiosity_animation.h"

namespace mflm {

// The exposure of a sequence: maps the area-weighted log-average radiance of the non-emitting
// patches that received light, over every rendered frame, to middle grey (0.18). Patches that
// nothing reached (a closed room's outer sides, faces met only from behind) are left out.
// View-independent and the same for every frame, so the sequence cannot flicker from exposure.
float auto_exposure(const RadiosityAnimation& r, int first_index, int last_index);

// Filmic curve (the ACES fit of Narkowicz 2015) then the sRGB transfer, to 8 bits.
void tone_map_srgb8(const std::vector<float>& radiance, float exposure,
                    std::vector<std::uint8_t>& out);

// The filmic curve alone, on linear exposed values (exposed for tests).
float filmic(float x);

}  // namespace mflm
