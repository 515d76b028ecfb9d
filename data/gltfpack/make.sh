#!/bin/sh
# make.sh — our scenes as gltfpack writes them (npm's gltfpack, meshoptimizer's own packer):
# EXT_meshopt_compression (-cc) over KHR_mesh_quantization, the dequantization on child nodes,
# nodes and meshes kept (-kn -km), animations as keyed (-af 0). Run from the repository root:
#   sh data/gltfpack/make.sh
set -e
dir=$(mktemp -d)
(cd "$dir" && npm install --silent gltfpack@1.3.0 > /dev/null)
for s in sliding_plate.gltf blender_cornell.glb; do
  "$dir/node_modules/.bin/gltfpack" -i "data/$s" -o "data/gltfpack/${s%.*}.glb" -cc -kn -km -af 0
done
rm -rf "$dir"
