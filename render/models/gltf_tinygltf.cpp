// tinygltf's implementation, compiled once. Images decode through Debian's libstb (linked, not
// compiled here).
#define TINYGLTF_IMPLEMENTATION
#include "render/models/tiny_gltf_include.h"
