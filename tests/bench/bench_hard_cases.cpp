// Speed of the hard numeric cases (docs/hard_cases.md), which the tests check for correctness
// only: does a frame of near-zero or denormal values cost more than an ordinary one?
// A 1024 x 512 checkerboard (16 px squares of two values) through ToFilmSpace -> Defocus 24 px
// -> FromFilmSpace, and through the film-space round trip alone, on ONE thread, per value pair.
// The *_ftz variants set flush-to-zero and denormals-are-zero (MXCSR) on that thread, which
// filmcomp itself never does: they show what FTZ/DAZ would buy.
#include <filmcomp/engine.h>
#include <filmcomp/scene.h>

#include <benchmark/benchmark.h>

#include <xmmintrin.h>

#include <string>

namespace {

using namespace filmcomp;

struct Values {
    const char* a;
    const char* b;
};

Scene scene(const Values& v, bool defocus) {
    std::string yaml = "filmcomp: 1\nnodes:\n";
    yaml += "  - {id: plate, type: Checkerboard, size: [1024, 512], square: 16, color_a: " + std::string(v.a) +
            ", color_b: " + v.b + "}\n";
    yaml += "  - {id: film, type: ToFilmSpace, in: plate}\n";
    yaml += defocus ? "  - {id: blur, type: Defocus, in: film, size: 24}\n  - {id: out, type: FromFilmSpace, in: blur}\n"
                    : "  - {id: out, type: FromFilmSpace, in: film}\n";
    return parseScene(yaml, "bench.yaml", "");
}

void run(benchmark::State& state, const Values& v, bool defocus, bool ftz) {
    const Scene s = scene(v, defocus);
    const unsigned int csr = _mm_getcsr();
    if (ftz) _mm_setcsr(csr | 0x8040);  // FTZ | DAZ
    for (auto _ : state) {
        RenderOptions o;
        o.threads = 1;
        o.cache = std::make_shared<Cache>(size_t(1) << 30);  // a cache of its own each time: nothing cached
        Engine engine(s.graph, o);
        benchmark::DoNotOptimize(engine.render("out").data());
    }
    _mm_setcsr(csr);
    state.SetLabel("1 thread");
}

const Values kNormal{"0.18", "0.8"}, kNearZero{"1e-30", "1e-25"}, kDenormal{"1e-40", "1e-42"}, kBlack{"0", "0"},
    kMixed{"0.5", "1e-40"};

void BM_Defocus_Normal(benchmark::State& s) { run(s, kNormal, true, false); }
void BM_Defocus_NearZero(benchmark::State& s) { run(s, kNearZero, true, false); }
void BM_Defocus_Denormal(benchmark::State& s) { run(s, kDenormal, true, false); }
void BM_Defocus_Denormal_ftz(benchmark::State& s) { run(s, kDenormal, true, true); }
void BM_Defocus_HalfDenormal(benchmark::State& s) { run(s, kMixed, true, false); }
void BM_Defocus_Black(benchmark::State& s) { run(s, kBlack, true, false); }
void BM_RoundTrip_Normal(benchmark::State& s) { run(s, kNormal, false, false); }
void BM_RoundTrip_NearZero(benchmark::State& s) { run(s, kNearZero, false, false); }
void BM_RoundTrip_Denormal(benchmark::State& s) { run(s, kDenormal, false, false); }
void BM_RoundTrip_Denormal_ftz(benchmark::State& s) { run(s, kDenormal, false, true); }

BENCHMARK(BM_Defocus_Normal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Defocus_NearZero)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Defocus_Denormal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Defocus_Denormal_ftz)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Defocus_HalfDenormal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Defocus_Black)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RoundTrip_Normal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RoundTrip_NearZero)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RoundTrip_Denormal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RoundTrip_Denormal_ftz)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
