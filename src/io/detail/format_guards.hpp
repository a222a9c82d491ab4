// Pre-validation of PLY, OFF and glTF files before Assimp 5.2 reads them.
// Assimp's readers for these formats are not hardened (they allocate what a
// header claims, trust lengths, overflow buffers or the stack, or misread
// valid files); each guard throws IoError for the inputs that would crash,
// hang, allocate out of proportion or be misread. docs/mesh-import.md lists
// what each rejects. Internal: not installed.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace rtaccel::io::detail {

// Validates a PLY file and returns the bytes to hand to Assimp: the same
// elements and body under a header Assimp reads as intended.
std::string guard_ply(const std::filesystem::path& file, const std::string& data);

// Validates an OFF file, which Assimp then reads unchanged.
void guard_off(const std::filesystem::path& file, const std::string& data);

// Validates a .gltf file or a binary .glb container.
void guard_gltf(const std::filesystem::path& file, std::string_view data);

}  // namespace rtaccel::io::detail
