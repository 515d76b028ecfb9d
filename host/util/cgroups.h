// cgroups.h — the directories of this process's cgroups: its own and every one above it.
#pragma once
#include <functional>
#include <string>

namespace mflm {

// Calls visit(dir) for each directory of this process's cgroups (/proc/self/cgroup) that holds
// `controller`'s files: under /sys/fs/cgroup for v2 ("0::/path"), under /sys/fs/cgroup/NAME for
// a v1 hierarchy naming the controller ("N:cpu,cpuacct:/path"); its own first, then each above it
// to the root, and last /sys/fs/cgroup itself (a container's namespaced root, where the path
// /proc/self/cgroup gives is the host's). A limit is the lowest over them all.
void for_each_cgroup_dir(const std::string& controller, const std::function<void(const std::string& dir)>& visit);
// The text of /proc/self/cgroup (empty where there is none).
std::string self_cgroup();
// The same over `self_cgroup` (the text of a /proc/self/cgroup) and a cgroup file system mounted
// at `root`.
void for_each_cgroup_dir(const std::string& controller, const std::string& self_cgroup, const std::string& root,
                         const std::function<void(const std::string& dir)>& visit);

}  // namespace mflm
