// cli_support.h — running the mflm program in a test: its exit code, stderr and stdout, a fresh
// working folder, and the checks every bad-input failure must pass.
#pragma once
#include <gtest/gtest.h>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace mflm::testing {

namespace fs = std::filesystem;

struct CliRun {
    int code = -1;
    std::string err, out;
    std::string last_line() const {
        std::string s = err;
        while (!s.empty() && s.back() == '\n') s.pop_back();
        const auto nl = s.rfind('\n');
        return nl == std::string::npos ? s : s.substr(nl + 1);
    }
};

inline std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

inline std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Runs mflm with `args` in `dir` (environment additions in `env`, e.g. "A=b ").
inline CliRun mflm(const std::vector<std::string>& args, const std::string& dir, const std::string& env = "") {
    std::string cmd = "cd " + quote(dir) + " && " + env + quote(MFLM_EXE);
    for (const auto& a : args) cmd += " " + quote(a);
    cmd += " >" + quote(dir + "/stdout.txt") + " 2>" + quote(dir + "/stderr.txt");
    CliRun r;
    const int st = std::system(cmd.c_str());
    r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    r.err = slurp(dir + "/stderr.txt");
    r.out = slurp(dir + "/stdout.txt");
    return r;
}

// A fresh, empty working directory for one test.
inline std::string work_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / "mflm_cli" / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d.string();
}

// The files a failed command must not leave behind (beside its logs).
inline std::vector<std::string> outputs_in(const std::string& dir) {
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string n = e.path().filename().string();
        if (n != "stdout.txt" && n != "stderr.txt" && n.rfind("scene", 0) != 0) left.push_back(n);
    }
    return left;
}
inline void write_text(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

// Expects a clean bad-input failure: exit 2, the last stderr line "mflm: ..." naming `names`,
// and no output file in `dir`.
inline void expect_bad_input(const CliRun& r, const std::string& dir, const std::string& names,
                      const std::string& says) {
    EXPECT_EQ(r.code, 2) << r.err;
    const std::string line = r.last_line();
    EXPECT_EQ(line.rfind("mflm: ", 0), 0u) << r.err;
    EXPECT_NE(line.find(names), std::string::npos) << "the message should name " << names << ": " << line;
    EXPECT_NE(line.find(says), std::string::npos) << "the message should say " << says << ": " << line;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    EXPECT_TRUE(outputs_in(dir).empty()) << "left behind: " << outputs_in(dir).front();
}

// `base` with `more` after it: one command's arguments and a variant's.
inline std::vector<std::string> with_args(std::vector<std::string> base, const std::vector<std::string>& more) {
    base.insert(base.end(), more.begin(), more.end());
    return base;
}

// Every patch's answer of a .radani, as `mflm stats --json --patches` prints it.
inline std::string patch_answer(const std::string& dir, const std::string& radani) {
    const CliRun r = mflm({"stats", radani, "--json", "--patches"}, dir);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.out;
}

// Starts mflm with `args` in `dir` in the background (stderr into stderr_bg.txt).
inline pid_t spawn_mflm(const std::vector<std::string>& args, const std::string& dir) {
    std::vector<std::string> argv_s = {"/bin/sh", "-c", ""};
    std::string cmd = "cd " + quote(dir) + " && exec " + quote(MFLM_EXE);
    for (const auto& a : args) cmd += " " + quote(a);
    cmd += " 2>" + quote(dir + "/stderr_bg.txt");
    argv_s[2] = cmd;
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    EXPECT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv.data(), environ), 0);
    return pid;
}

// Its exit code (128 + the signal that ended it).
inline int wait_exit(pid_t pid) {
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

// Whether `path` appeared within `seconds`.
inline bool wait_for_file(const std::string& path, double seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    while (!fs::exists(path)) {
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds)
            return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
}

}  // namespace mflm::testing
