#pragma once
// tinygltf as lapar uses it: every file must see the same configuration (the header's inline
// code refers to the image writer unless told there is none). lapar never writes glTF.
#ifndef TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#endif
#ifndef TINYGLTF_NO_EXTERNAL_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE_WRITE
#endif
#include <tiny_gltf.h>

// Accessor component types by their C names.
namespace lapar::gltf {
inline constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;
inline constexpr int kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
inline constexpr int kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
inline constexpr int kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
inline constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE;
inline constexpr int kShort = TINYGLTF_COMPONENT_TYPE_SHORT;
}  // namespace lapar::gltf
