// view_assets.h — the files of the page `mflm view` writes, embedded at build time: index.html
// and viewer.js (host/view/page/) and the pinned three.js (npm, host/view/package-lock.json).
#pragma once
#include <string_view>
#include <vector>

namespace mflm {

struct EmbeddedFile {
    const char* name;        // its path in the page's folder
    std::string_view bytes;
};

const std::vector<EmbeddedFile>& view_assets();
// Why three.js is not among them ("" when it is): npm was missing or failed when mflm was built.
const char* view_assets_missing();

}  // namespace mflm
