// scene.h — the scene as the engine sees it: nodes, meshes, materials and animation tracks,
// independent of the file format it came from.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace mflm {

struct Material {
    std::string name;
    glm::vec3 reflectance{0.8f};  // diffuse reflectance rho (baseColorFactor rgb)
    glm::vec3 emission{0.0f};     // emitted exitance E = pi * L_e (W/m^2)
    bool double_sided = false;
    int base_color_texture = -1;  // index into Scene::textures: multiplies the reflectance
    int base_color_texcoord = 0;  // which TEXCOORD_n it reads
    // KHR_texture_transform of the base colour texture: uv' = offset + R(rotation) (scale * uv),
    // R turning the uv counter-clockwise (the image clockwise); applied as the uvs are read
    glm::vec2 uv_offset{0.0f}, uv_scale{1.0f};
    float uv_rotation = 0.0f;
    // the factors reflectance and emission are made of, which KHR_animation_pointer animates:
    // reflectance = base_color x (1 - metallic), emission = pi x emissive x emissive_strength
    glm::vec3 base_color{0.8f};
    double metallic = 0.0;  // (in double, as the file gives it: 1 - metallic is formed there)
    glm::vec3 emissive{0.0f};
    float emissive_strength = 1.0f;
    void derive();  // reflectance and emission from the factors
};

// A decoded texture: linear rgb (the sRGB of baseColor textures undone), rows from the top.
enum class Wrap { Repeat, Clamp, Mirror };
struct Texture {
    int width = 0, height = 0;
    std::vector<float> rgb;
    Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
    // bilinear sample at texture coordinates (u, v), glTF convention (v down the image)
    glm::vec3 sample(float u, float v) const;
};

// One triangle list of a mesh with one material; positions in the mesh's own space.
struct Primitive {
    std::vector<glm::vec3> positions;    // with the morph targets at the mesh's weights
    std::vector<glm::vec2> texcoords;    // the material's TEXCOORD set, when it has a texture
    std::vector<std::uint32_t> indices;  // three per triangle, counter-clockwise = front
    int material = -1;                   // index into Scene::materials, -1 = the default
    // morph targets' POSITION displacements, one per position, target by target (empty: none)
    std::vector<std::vector<glm::vec3>> morph_targets;
    // skinning (JOINTS_n / WEIGHTS_n): `influences` joints per vertex, indices into the node's
    // skin's joints, and their weights; empty: not skinned
    int influences = 0;
    std::vector<std::uint32_t> joints;
    std::vector<float> weights;
};

struct Mesh {
    std::string name;
    std::vector<Primitive> primitives;
    std::vector<float> weights;  // the morph weights its positions are blended at
};

// A glTF skin: its joint nodes and the inverse bind matrix of each.
struct Skin {
    std::string name;
    std::vector<int> joints;
    std::vector<glm::dmat4> inverse_bind;
};

enum class Interpolation { Step, Linear, CubicSpline };
// A node's TRS, or (KHR_animation_pointer) a punctual light's intensity, colour or spot cone, or
// a material's baseColorFactor, metallicFactor, emissiveFactor or emissiveStrength.
enum class Path {
    Translation, Rotation, Scale,
    LightIntensity, LightColor, LightInnerCone, LightOuterCone,
    MaterialBaseColor, MaterialMetallic, MaterialEmissive, MaterialEmissiveStrength,
    Weights  // a node's morph weights
};

// One animated property of a node, a light or a material: keyframe times and values (vec3, vec4
// colour or quaternion xyzw, a scalar in x; with in/out tangents around each value for cubic
// splines), or a node's morph weights.
struct Channel {
    int node = -1;
    int light = -1;     // a light's channel (node -1)
    int material = -1;  // a material's channel (node -1)
    Path path = Path::Translation;
    Interpolation interpolation = Interpolation::Linear;
    std::vector<float> times;
    std::vector<glm::vec4> values;  // CUBICSPLINE: 3 per key (in-tangent, value, out-tangent)
    // Path::Weights: `values` is empty and these are the keys, one weight per morph target
    // (CUBICSPLINE: in-tangents, values, out-tangents, each a target count of them)
    std::vector<float> weights;
    std::size_t targets = 0;
};

// A glTF camera: perspective (yfov, aspect) or orthographic (xmag, ymag: half the view's width
// and height in scene units).
struct Camera {
    std::string name;
    bool orthographic = false;
    float yfov = 0.8f;         // radians
    float aspect = 0.0f;       // 0 = not given
    float xmag = 0.0f, ymag = 0.0f;
    float znear = 0.01f;
    float zfar = 0.0f;         // 0 = infinite
};

// A punctual light (KHR_lights_punctual) shining from its node: a point, a spot about the node's
// -Z axis, or a directional light along -Z.
enum class LightKind { Point, Spot, Directional };
// The luminous efficacy at which a light's photometric intensity (candela, lux) is read as
// radiometric (W/sr, W/m^2): the one glTF exporters assume (Blender writes a lamp of P watts as
// P / (4 pi) x 683 cd).
constexpr float kLumensPerWatt = 683.0f;

struct Light {
    std::string name;
    LightKind kind = LightKind::Point;
    glm::vec3 colour{1.0f};
    float file_intensity = 1.0f;  // as the file gives it: candela (lux for directional lights)
    // colour x file_intensity / kLumensPerWatt: radiant intensity (W/sr) for points and spots,
    // the irradiance of a plane facing the light (W/m^2) for directional lights
    glm::vec3 intensity{1.0f / kLumensPerWatt};
    float inner_cone = 0.0f, outer_cone = 0.78539816f;  // spot: radians from its axis
};

struct Node {
    std::string name;  // the glTF name, or node<index> when unnamed
    int parent = -1;
    std::vector<int> children;
    // in double, as the file gives them: a building at survey coordinates (a UTM northing is
    // 4.5e6 m) keeps millimetres only until Scene::origin is taken off (world_matrices)
    glm::dvec3 translation{0.0};
    glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
    glm::dvec3 scale{1.0};
    std::optional<glm::dmat4> matrix;  // a node given by matrix (not animatable)
    int mesh = -1;
    int camera = -1;
    int light = -1;  // index into Scene::lights
    int skin = -1;   // index into Scene::skins
};

struct Scene {
    std::string name;   // file stem
    std::string path;   // file it came from
    std::uint64_t content_hash = 0;  // FNV-1a of the file bytes
    std::vector<Node> nodes;
    std::vector<int> roots;  // nodes of the displayed scene
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Channel> channels;
    std::vector<Camera> cameras;
    std::vector<Light> lights;
    std::vector<Skin> skins;

    // The last keyframe time of any channel (0 without animation).
    float duration() const;
    // Where the engine's coordinates start: world positions less this point (in double) are
    // what becomes float. The loader sets it to the centre of the scene's box when the scene
    // lies far from the file's origin (georeferenced models), else leaves it at 0.
    glm::dvec3 origin{0.0};

    // Light l at time t, with its animation applied (intensity in W/sr or W/m^2, as Light).
    Light light_at(int l, float t) const;
    // Local transform of node n at time t, with its animation applied.
    glm::dmat4 local_matrix(int n, float t) const;
    // World transforms of every node at time t, composed in double, less the origin.
    std::vector<glm::mat4> world_matrices(float t) const;
    // The same in double and in the file's own frame (origin not taken off).
    std::vector<glm::dmat4> world_matrices_double(float t) const;
    // Whether node n's mesh takes a pose other than its positions: a skin, or an animation of its
    // morph weights.
    bool posed(int n) const;
    // Node n's morph weights at time t (its mesh's when nothing animates them).
    std::vector<float> morph_weights(int n, float t) const;
    // The positions of node n's primitive `prim` at time t, in the node's own space: its morph
    // targets at the node's weights at t, then skinned (glTF: each vertex placed by its joints'
    // world transforms times their inverse bind matrices) and brought back into the node's space,
    // so that the node's world transform places them. Throws InputError when a skinned node's
    // transform is singular.
    std::vector<glm::vec3> posed_positions(int n, std::size_t prim, float t) const;
    // A copy in which every posed node's mesh is a mesh of its own in its pose at time t, no
    // longer posed (morph weights and skin kept aside).
    Scene posed_at(float t) const;
    // The posed nodes whose pose differs between times in `times` (by more than 1e-6 of the
    // scene's extent `scale`).
    std::vector<int> deforming_nodes(const std::vector<float>& times, float scale) const;
    // The material of a primitive (a default grey for -1).
    const Material& material(int index) const;
    // Whether an animation channel changes material `index`.
    bool material_animated(int index) const;
    // A channel's bounds over every time, per component: the least and greatest it takes (a cubic
    // spline's bounded by its keys and tangents, segment by segment).
    static void channel_bounds(const Channel& c, glm::vec4& least, glm::vec4& greatest);
    // The material at time t, with its animation applied (factors clamped to their ranges).
    Material material_at(int index, float t) const;
    // Reflectance and emission no less, per channel, than the material's at any time: its
    // factors' greatest (metallic's least) over the file's value and every key, tangents too.
    Material material_greatest(int index) const;
};

}  // namespace mflm
