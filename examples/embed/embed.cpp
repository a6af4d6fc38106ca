// filmcomp as a library: a plate made in memory, defocused through film space, read back.
// Build against an installed filmcomp with find_package(filmcomp) or pkg-config (README).
#include <filmcomp/engine.h>
#include <filmcomp/version.h>

#include <cstdio>
#include <fstream>

int main(int argc, char** argv) {
    using filmcomp::Value;
    // 320 x 180 RGB: a dim ramp with a grid of bright lights, as an HDR plate has.
    filmcomp::MemoryImage plate{filmcomp::ImageBuffer({0, 0, 320, 180}, 3), {"R", "G", "B"}, {}, {}};
    for (int y = 0; y < 180; ++y)
        for (int x = 0; x < 320; ++x) {
            const bool light = x % 40 == 20 && y % 30 == 15;
            float* px = plate.pixels.pixel(x, y);
            px[0] = light ? 8.0f : float(x % 8) / 64;
            px[1] = light ? 6.0f : float(y % 8) / 64;
            px[2] = light ? 3.0f : 0.0625f;
        }
    filmcomp::GraphBuilder g;
    g.addImage("plate", plate)
        .add("film", "ToFilmSpace", {{"in", Value("plate")}})
        .add("blur", "Defocus", {{"in", Value("film")}, {"size", Value(15)}, {"aperture", Value::map({{"blades", Value(6)}})}})
        .add("out", "FromFilmSpace", {{"in", Value("blur")}});
    try {
        filmcomp::RenderOptions options;
        options.progress = [](double done) { std::fprintf(stderr, "\r%3.0f%%", 100 * done); };
        filmcomp::Engine engine(g.build(), options);
        const filmcomp::ImageBuffer out = engine.render("out");
        const float* light = out.pixel(20, 15);
        std::printf("\nfilmcomp %s: the light at (20, 15) after the blur: R=%.4f G=%.4f B=%.4f\n",
                    filmcomp::version(), light[0], light[1], light[2]);
        // The pixels as raw float32, row by row, for comparing with another renderer of this graph.
        if (argc > 1) std::ofstream(argv[1], std::ios::binary).write(reinterpret_cast<const char*>(out.data()), out.bytes());
    } catch (const filmcomp::Error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
