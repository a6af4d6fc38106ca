#pragma once
// Helpers shared by the engine-level tests.
#include <filmcomp/engine.h>
#include <filmcomp/scene.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace filmcomp::testing {

// A scene from YAML text; file positions in errors read "test.yaml:LINE:COL".
inline Scene sceneFromText(const std::string& yaml, const std::string& baseDir = "") {
    return parseScene(yaml, "test.yaml", baseDir);
}

// Options with a cache of their own: renders compared across thread counts must each compute
// their tiles, not find the other's in the process-wide cache.
inline RenderOptions isolatedOptions(int threads = 0, int tileSize = 128) {
    RenderOptions o;
    o.threads = threads;
    o.tileSize = tileSize;
    o.cache = std::make_shared<Cache>(size_t(1) << 30);
    return o;
}

inline ImageBuffer renderNode(const Scene& scene, const std::string& id, int threads = 0, int tileSize = 128,
                              const Box2i& region = {}) {
    Engine engine(scene.graph, isolatedOptions(threads, tileSize));
    return engine.render(id, region);
}

inline bool sameBits(const ImageBuffer& a, const ImageBuffer& b) {
    return a.box() == b.box() && a.channels() == b.channels() &&
           std::memcmp(a.data(), b.data(), a.bytes()) == 0;
}

// The error message a scene produces, or "" when it loads.
inline std::string loadError(const std::string& yaml, const LoadOptions& options = {}) {
    try {
        parseScene(yaml, "test.yaml", "", options);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

// A fresh empty folder under the system temp dir, removed at scope end.
class TempDir {
public:
    TempDir() {
        path_ = std::filesystem::temp_directory_path() /
                ("filmcomp-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    const std::filesystem::path& path() const { return path_; }
    std::string file(const std::string& name) const { return (path_ / name).string(); }

private:
    static int& counter() {
        static int c = 0;
        return c;
    }
    std::filesystem::path path_;
};

}  // namespace filmcomp::testing
