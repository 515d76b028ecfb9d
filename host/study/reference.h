// reference.h — what a study measures its runs against: analytic mesh means shipped beside the
// scene, a given .radani, the closed furnace's B = E / (1 - rho), or a converged solve (cached).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "cl/cl_context.h"
#include "engine/patch_scene.h"
#include "scene/scene.h"
#include "study/study.h"

namespace mflm {

// The exact mean radiosity of one mesh at one frame (SCENE.answers.json).
struct MeshAnswer {
    int frame;
    std::uint32_t first, count;  // the mesh's patches
    glm::dvec3 radiosity;
    double scale;  // what the error is relative to: |radiosity|, or for a black answer (a
                   // shadowed receiver) the frame's brightest answer
};

struct StudyReference {
    std::string kind;                 // "analytic: ...", "converged, N lines", "file PATH"
    std::vector<MeshAnswer> answers;  // when the scene ships answers; radiosity is then unused
    std::vector<float> radiosity;     // otherwise: [frame of span][patch][rgb]
};

// The reference of every frame of `span` (ps_span: the scene cut into patches over those frames).
// A converged reference is solved with 16 times the sweep's most lines (at least 4M) and cached
// under $XDG_CACHE_HOME/mflm/references by scene, frames, patch size, lines and estimator.
StudyReference study_reference(const StudyOptions& opt, const Scene& scene,
                               const PatchScene& ps_span, ClContext& cl);

}  // namespace mflm
