// cgroups.cpp — /proc/self/cgroup read, each cgroup walked up to its root.
#include "util/cgroups.h"

#include <fstream>
#include <sstream>

namespace mflm {
namespace {

// Whether a v1 hierarchy's comma-separated controllers name `controller`.
bool names(const std::string& controllers, const std::string& controller) {
    std::istringstream in(controllers);
    std::string c;
    while (std::getline(in, c, ','))
        if (c == controller) return true;
    return false;
}

}  // namespace

void for_each_cgroup_dir(const std::string& controller, const std::string& self_cgroup, const std::string& root,
                         const std::function<void(const std::string& dir)>& visit) {
    std::istringstream self(self_cgroup);
    std::string line;
    while (std::getline(self, line)) {
        const auto c1 = line.find(':'), c2 = c1 == std::string::npos ? c1 : line.find(':', c1 + 1);
        if (c2 == std::string::npos) continue;
        const std::string controllers = line.substr(c1 + 1, c2 - c1 - 1);
        const bool v2 = controllers.empty();
        if (!v2 && !names(controllers, controller)) continue;
        const std::string base = v2 ? root : root + "/" + controller;
        std::string path = line.substr(c2 + 1);
        for (;;) {
            visit(base + path);
            const auto slash = path.rfind('/');
            if (path.empty() || path == "/" || slash == std::string::npos) break;
            path = path.substr(0, slash);
        }
    }
    visit(root);
}

std::string self_cgroup() {
    std::ifstream in("/proc/self/cgroup");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

void for_each_cgroup_dir(const std::string& controller, const std::function<void(const std::string& dir)>& visit) {
    for_each_cgroup_dir(controller, self_cgroup(), "/sys/fs/cgroup", visit);
}

}  // namespace mflm
