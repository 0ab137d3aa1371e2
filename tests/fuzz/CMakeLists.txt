# libFuzzer target for lesson.json's parser and validator (./run test runs it briefly).
# Only the sources the parser needs are compiled, with the fuzzer's instrumentation: no FFmpeg,
# no GL (media are probed by a fake), so the clang build stays small.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LAPAR_BUILD_FUZZ needs clang++ (-DCMAKE_CXX_COMPILER=clang++)")
endif()

set(LESSON_PARSE_SRCS
  lesson/format/anchor_file.cpp lesson/format/lesson.cpp lesson/format/lesson_json.cpp lesson/format/lesson_loader.cpp
  lesson/format/lesson_parse_overlays.cpp lesson/format/lesson_parse_triggers.cpp lesson/format/lesson_parser.cpp
  lesson/format/lesson_paths.cpp lesson/player/reference_bands.cpp
  tracking/anchor/anchor_region.cpp tracking/motion/motion_types.cpp)
list(TRANSFORM LESSON_PARSE_SRCS PREPEND ${PROJECT_SOURCE_DIR}/)

add_executable(lapar_lesson_parse_fuzz lesson_parse_fuzz.cpp ${LESSON_PARSE_SRCS})
target_include_directories(lapar_lesson_parse_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(lapar_lesson_parse_fuzz PRIVATE
  -O1 -g -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer
  -fno-sanitize-recover=undefined)
target_link_options(lapar_lesson_parse_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(lapar_lesson_parse_fuzz PRIVATE opencv_core opencv_imgproc
  nlohmann_json::nlohmann_json)

# glTF loading: tinygltf and lapar's checks, images through Debian's libstb.
set(GLTF_PARSE_SRCS render/models/gltf_accessor.cpp render/models/gltf_convert.cpp render/models/gltf_convert_mesh.cpp
  render/models/gltf_tinygltf.cpp)
list(TRANSFORM GLTF_PARSE_SRCS PREPEND ${PROJECT_SOURCE_DIR}/)
add_executable(lapar_gltf_parse_fuzz gltf_parse_fuzz.cpp ${GLTF_PARSE_SRCS})
target_include_directories(lapar_gltf_parse_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(lapar_gltf_parse_fuzz PRIVATE
  -O1 -g -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer
  -fno-sanitize-recover=undefined)
target_link_options(lapar_gltf_parse_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(lapar_gltf_parse_fuzz PRIVATE opencv_core TinyGLTF::TinyGLTF PkgConfig::STB
  nlohmann_json::nlohmann_json)
