// test_scenes.h — builds glTF 2.0 files for tests and for data/: rooms, squares, animated objects,
// written with their binary data embedded as a base64 data URI.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace mflm::testing {

struct GMaterial {
    std::string name;
    glm::vec3 rho{0.5f};
    glm::vec3 emissive{0.0f};  // glTF emissiveFactor (radiance L_e)
    float strength = 1.0f;     // KHR_materials_emissive_strength (written when != 1)
    bool double_sided = false;
    std::string texture_uri;  // baseColorTexture image (a file beside the .gltf), clamped
};

struct GMesh {
    std::string name;
    std::vector<glm::vec3> positions;
    std::vector<std::uint32_t> indices;
    std::vector<glm::vec2> texcoords;  // TEXCOORD_0, one per position (optional)
    int material = 0;
    glm::vec3 translation{0.0f};
    glm::vec3 scale{1.0f};  // the node's scale (a negative one mirrors)
    // optional LINEAR translation animation
    std::vector<float> key_times;
    std::vector<glm::vec3> key_translations;
    std::string interpolation = "LINEAR";
    // optional morph targets (POSITION displacements, one per position) and a LINEAR animation
    // of their weights (weight_keys: weight_times.size() x targets)
    std::vector<std::vector<glm::vec3>> morph_targets;
    std::vector<float> weight_times, weight_keys;
    // optional skin of two joints: the first where the node stands, carrying its translation
    // keys; the second its child at bend_pivot (the mesh's space), turning about z by
    // bend_angles (radians, one per key time); joint1_weight: each position's weight on it
    std::vector<float> joint1_weight;
    glm::vec3 bend_pivot{0.0f};
    std::vector<float> bend_angles;

    // a planar quad a-b-c-d, counter-clockwise seen from its front
    void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d);
    void triangle(glm::vec3 a, glm::vec3 b, glm::vec3 c);
    // an axis-aligned box from lo to hi; faces outward (or inward for a room)
    void box(glm::vec3 lo, glm::vec3 hi, bool inward = false);
    // a planar quad wound so that its front faces `toward` (a point on the front side)
    void quad_facing(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 toward);
};

// A perspective camera on a node, looking down its local -Z; optional LINEAR translation keys.
struct GCamera {
    std::string name;
    float yfov = 0.8f;
    float aspect = 0.0f;  // 0: not written
    glm::vec3 translation{0.0f};
    glm::vec4 rotation{0.0f, 0.0f, 0.0f, 1.0f};  // quaternion xyzw
    std::vector<float> key_times;
    std::vector<glm::vec3> key_translations;
};

// A KHR_lights_punctual light on a node of its own (spots and directional lights shine down the
// node's local -Z); optional LINEAR translation keys.
struct GLight {
    std::string name;
    std::string type = "point";  // point | spot | directional
    glm::vec3 color{1.0f};
    float intensity = 1.0f;
    float inner_cone = 0.0f, outer_cone = 0.7853982f;
    glm::vec3 translation{0.0f};
    glm::vec4 rotation{0.0f, 0.0f, 0.0f, 1.0f};  // quaternion xyzw
    std::vector<float> key_times;
    std::vector<glm::vec3> key_translations;
    // optional KHR_animation_pointer keys of its intensity (file units)
    std::vector<float> intensity_times, intensity_keys;
    std::string intensity_interpolation = "LINEAR";
};

// A KHR_animation_pointer channel of scalar, vec3 or vec4 keys at any pointer.
struct GPointerChannel {
    std::string pointer;
    std::vector<float> times;
    std::vector<float> values;  // times.size() x components (x 3 for CUBICSPLINE)
    std::string type = "SCALAR";  // SCALAR | VEC3 | VEC4
    std::string interpolation = "LINEAR";
};

struct GScene {
    std::vector<GMaterial> materials;
    std::vector<GMesh> meshes;
    std::vector<GCamera> cameras;
    std::vector<GLight> lights;
    std::vector<GPointerChannel> pointer_channels;
};

// Writes `scene` as a .gltf file (binary data embedded as base64), or a .glb when the path ends
// in .glb.
void write_gltf(const GScene& scene, const std::string& path);

// --- scenes with known answers -------------------------------------------------------------
// A closed cube room (side `side`), every face emitting radiance le and reflecting rho:
// B = E / (1 - rho) everywhere, E = pi * le.
GScene furnace_room(float side, float rho, float le);
// Two parallel facing unit squares at distance `dist`: "emitter" (radiance le, rho 0) and
// "receiver" (rho given).
GScene parallel_squares(float dist, float rho_receiver, float le);
// Two unit squares sharing an edge at 90 degrees: "emitter" and "receiver".
GScene perpendicular_squares(float rho_receiver, float le);
// Emitter above a receiver with an occluding plate sliding out from between them over `frames`
// frames at 24 fps: frame 0 fully occluded, the last frame free.
GScene sliding_plate(int frames);
// The paper's test 1 in our make: a lit room of about 1400 polygons in which a 44-polygon arrow
// moves through `frames` frames at 24 fps.
GScene test1_room(int frames);
// test1_room with its arrow skinned: the tail bending 30 degrees either way about the shaft's
// middle as the arrow flies (a deforming mesh).
GScene test1_room_skinned(int frames);
// The paper's second test-1 sequence in our make: the test-1 room with three arrows (132 dynamic
// polygons) on different paths through `frames` frames.
GScene test1_sequence(int frames);
// The Cornell box (the published geometry, in metres, with the usual RGB reflectances and light),
// in which the short block slides and the camera dollies over `frames` frames at 24 fps.
GScene cornell_box(int frames);
// The paper's test 2 in our make: a furnished room of 3680 polygons in which a 126-polygon plane
// flies a straight diagonal path over `frames` frames, its length chosen so that the motion
// volume's area over the scene box's area (the paper's A_d / A) is `motion_ratio`.
GScene test2_plane(float motion_ratio, int frames);
// The paper's test 3 in our make: a room (6 polygons) holding 14 cubes (84 polygons), the first
// `moving` of them each on its own path, over `frames` frames.
GScene test3_cubes(int moving, int frames);

// A furnished room (10 x 3 x 8 m, a ceiling light, 20 boxes, 20 tessellated spheres) of about
// `triangles` triangles: the scenes of the intersection benchmark against Embree.
GScene furnished_room(int triangles);

}  // namespace mflm::testing
