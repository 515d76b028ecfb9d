// meshopt_views.h — EXT_meshopt_compression: every buffer view the extension compresses is
// decoded (meshoptimizer's attribute, triangle or index codec, then its filter) into the bytes its
// parent view names, so that accessors read it as if it had never been compressed.
#pragma once
#include <string>
#include <tiny_gltf.h>
#include <vector>

#include "scene/gltf_prepass.h"

namespace mflm {

// Sizes each placeholder (fallback) buffer as the file declared it, then decodes every compressed
// view of `model` in place. Throws InputError naming `path` for an extension object the spec
// forbids, a stream that does not decode, or a placeholder read by a view not compressed.
void decode_meshopt_views(tinygltf::Model& model, const std::vector<PlaceholderBuffer>& placeholders,
                          const std::string& path);

}  // namespace mflm
