// The exposure-space ops through the engine, as a render sees them, on a plate with highlights
// and a depth ramp in film space. The op's input tiles are computed first, so only the op is
// timed. Reports time per frame and source pixels per second (items_per_second).
//
//   build/bin/bench_exposure_ops                               everything (~3 minutes)
//   build/bin/bench_exposure_ops --benchmark_filter=Defocus/2048
#include <filmcomp/engine.h>
#include <filmcomp/scene.h>

#include "tests/image_files.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

namespace {

// A deterministic plate: dark texture, scattered HDR lights, depth ramp left (near) to right (far).
std::string plate(int width, int height) {
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("filmcomp_bench_plate_" + std::to_string(width) + "x" + std::to_string(height) + ".exr"))
                                 .string();
    if (std::filesystem::exists(path)) return path;
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    filmcomp::testing::writeExr(path, width, height, {"R", "G", "B", "Z"}, [&](int x, int, int c) {
        if (c == 3) return 1.f + 9.f * float(x) / float(width);
        const float r = u(rng);
        return r > 0.999f ? 8.f + 40.f * u(rng) : 0.02f + 0.2f * r;
    });
    return path;
}

// Times `op` (a YAML node body reading `film`) on a width x height plate.
void exposureOp(benchmark::State& state, int width, int height, const std::string& op, int threads) {
    const std::string scene = "filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate(width, height) +
                              "}\n  - {id: film, type: ToFilmSpace, in: plate}\n  - {id: op, in: film, " + op + "}\n";
    const filmcomp::Scene s = filmcomp::parseScene(scene, "bench.yaml", "");
    for (auto _ : state) {
        state.PauseTiming();
        filmcomp::RenderOptions options;
        options.threads = threads;
        options.cache = std::make_shared<filmcomp::Cache>(size_t(1) << 30);  // nothing from the last iteration
        filmcomp::Engine engine(s.graph, options);
        engine.render("film");
        state.ResumeTiming();
        benchmark::DoNotOptimize(engine.render("op"));
    }
    // items_per_second = source pixels per second (1e9 / it = ns per pixel).
    state.SetItemsProcessed(int64_t(state.iterations()) * width * height);
}

void add(const std::string& name, int width, int height, const std::string& op, int threads, int iterations) {
    benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& st) { exposureOp(st, width, height, op, threads); })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(iterations)
        ->UseRealTime();
}

// The node's defaults (binary stains) unless `antialias`.
std::string defocus(int maxDiameter, const std::string& quality, bool occlusion, bool antialias = false) {
    return "type: Defocus, quality: " + quality + ", occlusion: " + (occlusion ? "true" : "false") +
           ", antialias: " + (antialias ? "true" : "false") + ", curve: {points: [[1, 0], [10, " +
           std::to_string(maxDiameter) + "]]}";
}

void registerAll() {
    const std::string hd = "2048x1080";
    for (int threads : {1, 2})
        for (int d : {8, 16, 32, 64, 128})
            for (const char* q : {"exact", "fast", "multires", "preview"})
                add("Defocus/" + hd + "/d" + std::to_string(d) + "/" + q + "/threads" + std::to_string(threads), 2048,
                    1080, defocus(d, q, false), threads, 2);
    for (int d : {16, 64, 128})
        for (const char* q : {"exact", "fast"})
            add("Defocus/" + hd + "/d" + std::to_string(d) + "/" + q + "+occlusion/threads2", 2048, 1080,
                defocus(d, q, true), 2, 2);
    for (int d : {16, 64})
        add("Defocus/" + hd + "/d" + std::to_string(d) + "/reference/threads2", 2048, 1080, defocus(d, "reference", false), 2,
            1);
    // What anti-aliased stains cost (docs/antialias.md): the same frames with antialias: true.
    for (int d : {16, 64, 128})
        for (const bool occlusion : {false, true})
            add("Defocus/" + hd + "/d" + std::to_string(d) + "/exact" + (occlusion ? "+occlusion" : "") +
                    "/antialias/threads2",
                2048, 1080, defocus(d, "exact", occlusion, true), 2, 2);
    add("Defocus/4096x2160/d128/exact/threads2", 4096, 2160, defocus(128, "exact", false), 2, 1);
    add("Defocus/4096x2160/d128/exact+occlusion/threads2", 4096, 2160, defocus(128, "exact", true), 2, 1);
    add("Defocus/4096x2160/d128/fast/threads2", 4096, 2160, defocus(128, "fast", false), 2, 1);
    add("Defocus/4096x2160/d128/fast+occlusion/threads2", 4096, 2160, defocus(128, "fast", true), 2, 1);
    // A shot mostly in focus: the nearest sixth of the depths blurs up to 128 px, the rest is
    // sharp. What the per-cell reach saves: sharp tiles neither pull nor stain their neighbours.
    add("Defocus/4096x2160/near128-rest-sharp/exact+occlusion/threads2", 4096, 2160,
        "type: Defocus, curve: {points: [[1, 128], [2.5, 0], [10, 0]]}", 2, 1);
    for (int length : {8, 32, 128})
        add("MotionBlur/" + hd + "/length" + std::to_string(length) + "/threads2", 2048, 1080,
            "type: MotionBlur, length: " + std::to_string(length) + ", angle: 30", 2, 2);
    // Emitters: the plate has ~0.1% lights of 8..48; thresholds pick more or fewer of them.
    for (int threshold : {40, 20, 8})
        for (int length : {30, 120})
            add("Flare/" + hd + "/threshold" + std::to_string(threshold) + "/length" + std::to_string(length) + "/threads2",
                2048, 1080,
                "type: Flare, streaks: 6, threshold: " + std::to_string(threshold) + ", length: " + std::to_string(length),
                2, 2);
}

}  // namespace

int main(int argc, char** argv) {
    registerAll();
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
