// make_data.cpp — writes the example scenes of data/ (run: build/tests/make_data data).
#include <cstdio>
#include <string>

#include <fstream>
#include <nlohmann/json.hpp>

#include "support/test_scenes.h"
#include "support/view_factors.h"

int main(int argc, char** argv) {
    using namespace mflm::testing;
    std::string dir = argc > 1 ? argv[1] : "data";
    write_gltf(test1_room(60), dir + "/test1_room.gltf");
    write_gltf(test1_room_skinned(60), dir + "/test1_room_skinned.gltf");
    write_gltf(furnace_room(1.0f, 0.6f, 1.0f), dir + "/furnace_room.gltf");
    write_gltf(parallel_squares(1.0f, 0.5f, 1.0f), dir + "/parallel_squares.gltf");
    write_gltf(perpendicular_squares(0.5f, 1.0f), dir + "/perpendicular_squares.gltf");
    write_gltf(sliding_plate(24), dir + "/sliding_plate.gltf");
    write_gltf(cornell_box(48), dir + "/cornell_box.gltf");
    write_gltf(test1_sequence(180), dir + "/test1_sequence.gltf");
    // the intersection benchmark's scenes (bench_embree), binary to stay small
    write_gltf(furnished_room(20000), dir + "/furnished_room_20k.glb");
    write_gltf(furnished_room(200000), dir + "/furnished_room_200k.glb");
    // test 2 at the paper's four motion-volume ratios A_d / A
    for (const char* r : {"0.3", "0.2", "0.08", "0.03"})
        write_gltf(test2_plane(std::stof(r), 120), dir + "/test2_plane_" + r + ".gltf");
    for (int moving : {1, 3, 5, 8, 10})
        write_gltf(test3_cubes(moving, 60), dir + "/test3_cubes_" + std::to_string(moving) + ".gltf");
    // the answers of the analytic scenes, read by `mflm study` (mesh means of B, W/m^2)
    auto answers = [&](const std::string& name, const nlohmann::json& frames, const char* why) {
        nlohmann::json doc = {{"description", why}, {"frames", frames}};
        std::ofstream(dir + "/" + name + ".answers.json") << doc.dump(1) << "\n";
    };
    const double E = kPi * 1.0;  // emitted exitance of the unit-radiance light
    const double Fp = parallel_view_factor(1, 1, 1), Fq = perpendicular_view_factor(1, 1, 1);
    auto grey = [](double v) { return nlohmann::json::array({v, v, v}); };
    answers("parallel_squares",
            {{{"frame", 0},
              {"meshes", {{"emitter", {{"radiosity", grey(E)}}},
                          {"receiver", {{"radiosity", grey(0.5 * E * Fp)}}}}}}},
            "B_receiver = rho E F, F of two facing unit squares at distance 1 (the emitter reflects nothing)");
    answers("perpendicular_squares",
            {{{"frame", 0},
              {"meshes", {{"emitter", {{"radiosity", grey(E)}}},
                          {"receiver", {{"radiosity", grey(0.5 * E * Fq)}}}}}}},
            "B_receiver = rho E F, F of two perpendicular unit squares sharing an edge");
    answers("sliding_plate",
            {{{"frame", 0},
              {"meshes", {{"emitter", {{"radiosity", grey(E)}}}, {"receiver", {{"radiosity", grey(0.0)}}}}}},
             {{"frame", 23},
              {"meshes", {{"emitter", {{"radiosity", grey(E)}}},
                          {"receiver", {{"radiosity", grey(0.5 * E * Fp)}}}}}}},
            "frame 0: the black plate hides the emitter; frame 23: the plate is out of the way");
    std::printf("wrote the example scenes into %s\n", dir.c_str());
    return 0;
}
