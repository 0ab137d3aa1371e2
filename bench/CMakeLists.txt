# Benchmarks and accuracy evaluations. Shell scripts here drive the lapar binary against peers
# (ffmpeg); C++ micro-benchmarks use Google Benchmark.
find_package(benchmark QUIET)
file(GLOB BENCH_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(benchmark_FOUND AND BENCH_SRCS)
  foreach(src IN LISTS BENCH_SRCS)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE lapar_render benchmark::benchmark benchmark::benchmark_main)
  endforeach()
endif()

# ---- anchors: the accuracy evaluation, a plain executable (bench/eval_anchors.sh) ----
add_executable(eval_anchors eval_anchors.cpp eval_anchors_scenes.cpp eval_anchors_tissue.cpp
               eval_anchors_metrics.cpp eval_anchors_render.cpp)
target_include_directories(eval_anchors PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(eval_anchors PRIVATE lapar_synth)

# ---- instrument tips: accuracy and speed of the tip detectors and tracker, a plain
# executable (bench/eval_tips.sh drives it over lapar synth sequences and the cholec footage) ----
add_executable(eval_tips eval_tips.cpp)
target_include_directories(eval_tips PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(eval_tips PRIVATE lapar_tracking nlohmann_json::nlohmann_json)

# ---- calibration and stereo: does a calibration rectify its stereo video? ----
add_executable(stereo_check stereo_check.cpp)
target_include_directories(stereo_check PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(stereo_check PRIVATE lapar_tracking)

# ---- glTF models: loads the shared conformance set, checks each loads or is refused
# as expected (bench/, since it reads ../shared/data) ----
add_executable(gltf_conformance gltf_conformance.cpp)
target_include_directories(gltf_conformance PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gltf_conformance PRIVATE lapar_render)

# ---- glTF contact sheet: renders the conformance set's models beside their reference
# pictures into docs/ (a bench tool: reads ../shared/data; may use OpenCV's image codecs) ----
add_executable(gltf_contact_sheet gltf_contact_sheet.cpp)
target_include_directories(gltf_contact_sheet PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gltf_contact_sheet PRIVATE lapar_render opencv_imgcodecs opencv_imgproc)
