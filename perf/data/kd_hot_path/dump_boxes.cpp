// Writes each scene's triangle boxes (float x 6 per triangle, native byte order) to OUT/NAME.boxes,
// so that ab_bench.cpp, compiled against several commits' headers, reads the same input.
// Usage: dump_boxes OUT SCENE...   (any SCENE spec that 'agglo build' takes)
#include <agglo/scene/scene.hpp>
#include <agglo/scene/spec.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: dump_boxes OUT SCENE...\n");
        return 2;
    }
    for (int i = 2; i < argc; ++i) {
        const agglo::Scene scene = agglo::load_scene(argv[i]);
        const std::vector<agglo::Box> boxes = agglo::triangle_boxes(scene.triangles);
        std::string name = std::filesystem::path(argv[i]).stem().string();
        std::ofstream out(std::filesystem::path(argv[1]) / (name + ".boxes"), std::ios::binary);
        out.write(reinterpret_cast<const char*>(boxes.data()), std::streamsize(boxes.size() * sizeof(agglo::Box)));
        std::printf("%s %zu\n", name.c_str(), boxes.size());
    }
}
