// gltf_materials.cpp — glTF materials and textures into the scene's reflectance, emission and
// texture tables.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "scene/gltf_parts.h"
#include "util/error.h"

namespace mflm {
namespace {

// KHR_texture_transform of a base colour texture into the material (Material::uv_offset ...).
void read_texture_transform(const tinygltf::ExtensionMap& extensions, const GltfReader& rd,
                            Material& mat) {
    auto tt = extensions.find("KHR_texture_transform");
    if (tt == extensions.end()) return;
    const tinygltf::Value& v = tt->second;
    auto number = [&](const tinygltf::Value& x) {
        const double d = x.IsNumber() ? x.GetNumberAsDouble() : 0.0;
        if (!x.IsNumber() || !std::isfinite(d))
            rd.fail("material '" + mat.name + "': KHR_texture_transform holds a "
                    "value that is not a finite number");
        return float(d);
    };
    auto pair = [&](const char* key, glm::vec2 def) {
        if (!v.Has(key)) return def;
        const tinygltf::Value& a = v.Get(key);
        if (!a.IsArray() || a.ArrayLen() != 2)
            rd.fail("material '" + mat.name + "': KHR_texture_transform " + key +
                    " is not two numbers");
        return glm::vec2(number(a.Get(0)), number(a.Get(1)));
    };
    mat.uv_offset = pair("offset", glm::vec2(0.0f));
    mat.uv_scale = pair("scale", glm::vec2(1.0f));
    if (v.Has("rotation")) mat.uv_rotation = number(v.Get("rotation"));
    if (v.Has("texCoord")) mat.base_color_texcoord = int(number(v.Get("texCoord")));
}

}  // namespace

void read_materials(const tinygltf::Model& model, const GltfReader& rd, Scene& scene, const Warn& warn) {
    for (std::size_t i = 0; i < model.materials.size(); ++i) {
        const auto& gm = model.materials[i];
        Material mat;
        mat.name = gm.name.empty() ? "material" + std::to_string(i) : gm.name;
        mat.base_color = vec3_or(gm.pbrMetallicRoughness.baseColorFactor, glm::vec3(1.0f));
        // the metallic workflow: a metal reflects specularly, so the diffuse part is
        // baseColor x (1 - metallic) (metallicFactor defaults to 1 in glTF)
        const double metallic = gm.pbrMetallicRoughness.metallicFactor;
        if (!std::isfinite(metallic) || metallic < 0.0 || metallic > 1.0)
            rd.fail("material '" + mat.name + "': metallicFactor must lie in [0, 1]");
        if (gm.pbrMetallicRoughness.metallicRoughnessTexture.index >= 0)
            warn("material '" + mat.name + "': metallicRoughnessTexture is not read; metallic "
                 "is metallicFactor (" + std::to_string(metallic) + ")");
        mat.metallic = metallic;
        mat.emissive = vec3_or(gm.emissiveFactor, glm::vec3(0.0f));
        // (tinygltf keeps the pbrMetallicRoughness keys the file gives in `values`; an emitter
        // shows its light whatever it reflects)
        if (metallic >= 1.0 && glm::any(glm::greaterThan(mat.base_color, glm::vec3(0.0f))) &&
            !glm::any(glm::greaterThan(mat.emissive, glm::vec3(0.0f))))
            warn("material '" + mat.name + "' is a metal (metallicFactor 1" +
                 (gm.values.count("metallicFactor") ? "" : ", glTF's default when a file gives none") +
                 "): radiosity carries diffuse light only, so it reflects none and looks black; a "
                 "metallicFactor below 1 gives it its colour");
        auto it = gm.extensions.find("KHR_materials_emissive_strength");
        if (it != gm.extensions.end() && it->second.Has("emissiveStrength"))
            mat.emissive_strength = static_cast<float>(it->second.Get("emissiveStrength").GetNumberAsDouble());
        if (!std::isfinite(mat.emissive_strength) || mat.emissive_strength < 0.0f)
            rd.fail("material '" + mat.name + "': emissiveStrength must be finite and >= 0");
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(mat.base_color[c]) || mat.base_color[c] < 0.0f || mat.base_color[c] > 1.0f)
                rd.fail("material '" + mat.name + "': baseColorFactor must lie in [0, 1]");
            if (!std::isfinite(mat.emissive[c]) || mat.emissive[c] < 0.0f)
                rd.fail("material '" + mat.name + "': emissiveFactor must be finite and >= 0");
        }
        mat.derive();
        mat.double_sided = gm.doubleSided;
        const auto& tex = gm.pbrMetallicRoughness.baseColorTexture;
        if (tex.index >= 0) {
            if (tex.index >= int(model.textures.size()))
                rd.fail("material '" + mat.name + "': texture " + std::to_string(tex.index) +
                        " does not exist");
            mat.base_color_texture = tex.index;
            mat.base_color_texcoord = tex.texCoord;
            read_texture_transform(tex.extensions, rd, mat);
        }
        scene.materials.push_back(mat);
    }
}

void read_textures(const tinygltf::Model& model, const GltfReader& rd, Scene& scene) {
    // textures: decoded by tinygltf; baseColor is sRGB-encoded, the reflectance is linear
    for (std::size_t i = 0; i < model.textures.size(); ++i) {
        const auto& gt = model.textures[i];
        Texture t;
        if (gt.source < 0 || gt.source >= int(model.images.size()))
            rd.fail("texture " + std::to_string(i) + " has no image");
        const auto& img = model.images[std::size_t(gt.source)];
        if (img.width <= 0 || img.height <= 0 || img.image.empty() || img.component < 1)
            rd.fail("texture " + std::to_string(i) + ": image '" + img.uri + "' could not be read");
        if (img.bits != 8 && img.bits != 16)
            rd.fail("texture " + std::to_string(i) + ": images of " + std::to_string(img.bits) +
                    " bits are not supported");
        t.width = img.width;
        t.height = img.height;
        t.rgb.resize(std::size_t(t.width) * std::size_t(t.height) * 3);
        const std::size_t bpc = img.bits == 16 ? 2 : 1, comp = std::size_t(img.component);
        if (img.image.size() < std::size_t(t.width) * std::size_t(t.height) * comp * bpc)
            rd.fail("texture " + std::to_string(i) + ": the image data is short");
        auto srgb_to_linear = [](float c) {
            return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
        };
        for (std::size_t px = 0; px < std::size_t(t.width) * std::size_t(t.height); ++px)
            for (std::size_t c = 0; c < 3; ++c) {
                const std::size_t ch = std::min(c, comp >= 3 ? c : std::size_t(0));
                const std::size_t at = (px * comp + ch) * bpc;
                float v = bpc == 2 ? float(img.image[at] | (img.image[at + 1] << 8)) / 65535.0f
                                   : float(img.image[at]) / 255.0f;
                t.rgb[px * 3 + c] = srgb_to_linear(v);
            }
        if (gt.sampler >= 0 && gt.sampler < int(model.samplers.size())) {
            auto mode = [](int w) {
                return w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE ? Wrap::Clamp
                       : w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? Wrap::Mirror
                                                                   : Wrap::Repeat;
            };
            t.wrap_s = mode(model.samplers[std::size_t(gt.sampler)].wrapS);
            t.wrap_t = mode(model.samplers[std::size_t(gt.sampler)].wrapT);
        }
        scene.textures.push_back(std::move(t));
    }
}

}  // namespace mflm
