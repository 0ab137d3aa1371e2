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
