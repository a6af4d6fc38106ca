// Embedding filmcomp as a library: build a graph in code (no YAML, no files), render one region of
// one node into memory, and read pixels back.
#include <filmcomp/engine.h>
#include <filmcomp/graph.h>

#include <cstdio>

int main() {
    using filmcomp::Value;
    filmcomp::GraphBuilder g;
    // A black plate with a few bright "lights" on it: the checkerboard's rare bright squares.
    g.add("plate", "Checkerboard",
          {{"size", Value(Value::List{Value(320), Value(180)})},
           {"square", Value(40)},
           {"color_a", Value(0.02)},
           {"color_b", Value(Value::List{Value(4.0), Value(3.0), Value(1.5)})}});
    g.add("film", "ToFilmSpace", {{"in", Value("plate")}});
    g.add("blur", "Defocus", {{"in", Value("film")}, {"size", Value(15)}});
    g.add("out", "FromFilmSpace", {{"in", Value("blur")}});

    try {
        filmcomp::RenderOptions options;
        options.tileSize = 64;
        filmcomp::Engine engine(g.build(), options);
        const filmcomp::Box2i region{100, 60, 140, 100};
        filmcomp::ImageBuffer pixels = engine.render("out", region);
        const float* centre = pixels.pixel(120, 80);
        std::printf("pixel (120, 80): R=%.4f G=%.4f B=%.4f\n", centre[0], centre[1], centre[2]);
        std::printf("tiles computed: plate %lld, blur %lld, out %lld\n", engine.stats().nodes.at("plate").tiles,
                    engine.stats().nodes.at("blur").tiles, engine.stats().nodes.at("out").tiles);
    } catch (const filmcomp::Error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
