// embree_scene.h — Embree 3 over our triangles for the benchmarks: every hit of a line (a filter
// that records and rejects each), or a ray's closest hit past its start.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "shared/mflm_shared.h"

namespace mflm {

// Every hit of a ray: the filter records it and rejects it, so traversal goes on.
struct HitCollector {
    RTCIntersectContext context;  // first: the filter receives a pointer to it
    std::uint64_t hits = 0;
    std::vector<std::pair<float, std::uint32_t>>* record = nullptr;
};

inline void collect_all(const RTCFilterFunctionNArguments* args) {
    auto* c = reinterpret_cast<HitCollector*>(args->context);
    const RTCRay* ray = reinterpret_cast<const RTCRay*>(args->ray);
    const RTCHit* hit = reinterpret_cast<const RTCHit*>(args->hit);
    ++c->hits;
    if (c->record) c->record->emplace_back(ray->tfar, hit->primID);
    args->valid[0] = 0;  // not the closest: keep looking
}

struct EmbreeScene {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    // all_hits: every hit goes through collect_all; otherwise the scene answers closest hits
    bool all_hits;
    EmbreeScene(const std::vector<MfTriangle>& tris, int threads, bool all_hits_ = true) : all_hits(all_hits_) {
        const std::string config = "threads=" + std::to_string(threads);
        device = rtcNewDevice(config.c_str());
        if (!device) throw std::runtime_error("Embree: no device");
        scene = rtcNewScene(device);
        // medium quality: no spatial splits, which would show a triangle to the filter twice;
        // robust: watertight, as our test is
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
        rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * tris.size()));
        auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris.size()));
        for (std::size_t t = 0; t < tris.size(); ++t) {
            for (int k = 0; k < 3; ++k) {
                v[9 * t + k] = tris[t].v0[k];
                v[9 * t + 3 + k] = tris[t].v1[k];
                v[9 * t + 6 + k] = tris[t].v2[k];
            }
            for (unsigned k = 0; k < 3; ++k) idx[3 * t + k] = unsigned(3 * t + k);
        }
        if (all_hits) rtcSetGeometryIntersectFilterFunction(g, collect_all);
        rtcCommitGeometry(g);
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
        rtcCommitScene(scene);
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;
    ~EmbreeScene() {
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
    }
    std::uint64_t intersect(const MfLine& l, HitCollector& c) const {
        rtcInitIntersectContext(&c.context);
        RTCRayHit rh = ray_hit(l, 0.0f);
        const std::uint64_t before = c.hits;
        rtcIntersect1(scene, &c.context, &rh);
        return c.hits - before;
    }
    // The closest hit of the ray o + t d, t in (t_near, 1]: its t, or a negative value for none
    // (a scene made with all_hits false).
    float closest(const MfLine& l, float t_near) const {
        if (all_hits) throw std::logic_error("closest() on a scene made to collect every hit");
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh = ray_hit(l, t_near);
        rtcIntersect1(scene, &context, &rh);
        return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1.0f : rh.ray.tfar;
    }
    // The segment o + t d, t in [t_near, 1] (the chord, as our kernels take it), no hit yet.
    static RTCRayHit ray_hit(const MfLine& l, float t_near) {
        RTCRayHit rh{};
        rh.ray.org_x = l.o[0];
        rh.ray.org_y = l.o[1];
        rh.ray.org_z = l.o[2];
        rh.ray.dir_x = l.d[0];
        rh.ray.dir_y = l.d[1];
        rh.ray.dir_z = l.d[2];
        rh.ray.tnear = t_near;
        rh.ray.tfar = 1.0f;
        rh.ray.mask = 0xffffffffu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        return rh;
    }
};

}  // namespace mflm
