// The Defocus node through the engine, as a render sees it: depth-driven stains on a plate with
// highlights, film space in and out of the measurement (its input tiles are computed first, so
// only the scatter is timed). Reports time per frame and source pixels per second.
//
//   build/bin/bench_defocus                       all sizes
//   build/bin/bench_defocus --benchmark_filter=2048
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

void defocus(benchmark::State& state, int width, int height, int maxDiameter, const char* quality, int threads) {
    const std::string scene = "filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate(width, height) +
                              "}\n  - {id: film, type: ToFilmSpace, in: plate}\n"
                              "  - {id: blur, type: Defocus, in: film, quality: " + quality +
                              ", curve: {points: [[1, 0], [10, " + std::to_string(maxDiameter) + "]]}}\n";
    const filmcomp::Scene s = filmcomp::parseScene(scene, "bench.yaml", "");
    for (auto _ : state) {
        state.PauseTiming();
        filmcomp::RenderOptions options;
        options.threads = threads;
        filmcomp::Engine engine(s.graph, options);
        engine.render("film");
        state.ResumeTiming();
        benchmark::DoNotOptimize(engine.render("blur"));
    }
    // items_per_second = source pixels per second (1e9 / it = ns per pixel).
    state.SetItemsProcessed(int64_t(state.iterations()) * width * height);
}

void registerAll() {
    for (int threads : {1, 2})
        for (int d : {8, 16, 32, 64, 128})
            for (const char* q : {"exact", "multires", "preview"})
                benchmark::RegisterBenchmark(("Defocus/2048x1080/d" + std::to_string(d) + "/" + q + "/threads" +
                                              std::to_string(threads)).c_str(),
                                             [=](benchmark::State& st) { defocus(st, 2048, 1080, d, q, threads); })
                    ->Unit(benchmark::kMillisecond)
                    ->Iterations(2)
                    ->UseRealTime();
    for (int d : {16, 64})
        benchmark::RegisterBenchmark(("Defocus/2048x1080/d" + std::to_string(d) + "/reference/threads2").c_str(),
                                     [=](benchmark::State& st) { defocus(st, 2048, 1080, d, "reference", 2); })
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1)
            ->UseRealTime();
    benchmark::RegisterBenchmark("Defocus/4096x2160/d128/exact/threads2",
                                 [](benchmark::State& st) { defocus(st, 4096, 2160, 128, "exact", 2); })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->UseRealTime();
}

}  // namespace

int main(int argc, char** argv) {
    registerAll();
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
