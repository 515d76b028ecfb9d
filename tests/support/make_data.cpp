// make_data.cpp — writes the example scenes of data/ (run: build/tests/make_data data).
#include <cstdio>
#include <string>

#include "support/test_scenes.h"

int main(int argc, char** argv) {
    using namespace mflm::testing;
    std::string dir = argc > 1 ? argv[1] : "data";
    write_gltf(test1_room(60), dir + "/test1_room.gltf");
    write_gltf(furnace_room(1.0f, 0.6f, 1.0f), dir + "/furnace_room.gltf");
    write_gltf(parallel_squares(1.0f, 0.5f, 1.0f), dir + "/parallel_squares.gltf");
    write_gltf(perpendicular_squares(0.5f, 1.0f), dir + "/perpendicular_squares.gltf");
    write_gltf(sliding_plate(24), dir + "/sliding_plate.gltf");
    write_gltf(cornell_box(48), dir + "/cornell_box.gltf");
    std::printf("wrote the example scenes into %s\n", dir.c_str());
    return 0;
}
