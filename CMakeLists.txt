cmake_minimum_required(VERSION 3.22)
project(lapar VERSION 0.1.0 LANGUAGES CXX)

# Release by default: export speed is a feature and the benchmarks build this way.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LAPAR_BUILD_TESTS "Build the tests" ON)
option(LAPAR_BUILD_BENCH "Build the benchmarks" ON)
option(LAPAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-missing-field-initializers)
if(LAPAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies (all Debian packages; see ./run for the package list) ----
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video features2d calib3d tracking ml objdetect)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(glfw3 3.3 REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Freetype REQUIRED)
find_package(Fontconfig REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET
  libavformat libavcodec libavutil libswscale libavdevice)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # glTF images, through tinygltf
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)  # lapar author's UI (GLFW + OpenGL3 back ends)

# Unity build: each library compiles as one source (or a few) instead of one per file, so the
# headers every file includes (OpenCV, nlohmann::json, CLI11's inline code) are parsed and
# code-generated once per library rather than once per file. Off, every file is compiled on
# its own (./run sanitize does that, which also shows each file includes what it uses).
option(LAPAR_UNITY_BUILD "Compile each library as one source (or a few)" ON)
# lapar_unity(TARGET [BATCHES]): TARGET's sources in BATCHES (default 1) sources of equal size.
function(lapar_unity target)
  if(NOT LAPAR_UNITY_BUILD)
    return()
  endif()
  set(batches 1)
  if(ARGC GREATER 1)
    set(batches ${ARGV1})
  endif()
  get_target_property(srcs ${target} SOURCES)
  list(LENGTH srcs n)
  math(EXPR size "(${n} + ${batches} - 1) / ${batches}")
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${size})
  # Types of one file's anonymous namespace inside a class of that file are fine; in a unity
  # source GCC takes the file for a header and warns.
  target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
endfunction()

# Sources are globbed per module folder (sub-folders included) so each folder is self-describing.
# Every module is one library that links only the modules it may use (docs/ARCHITECTURE.md);
# tests/architecture checks the same graph from the includes.
function(lapar_module_sources out dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  set(${out} ${srcs} PARENT_SCOPE)
endfunction()

# ---- media: FFmpeg decode/encode, cameras, image sequences (no GL) ----
lapar_module_sources(MEDIA_SRCS media)
add_library(lapar_media STATIC ${MEDIA_SRCS})
lapar_unity(lapar_media)
target_include_directories(lapar_media PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# No opencv_imgcodecs: Debian's pulls in GDAL, GDCM, HDF5 (~300 libraries, ~45 MB resident);
# images go through FFmpeg instead (media/ffmpeg/image_io.h). Tests may use it.
target_link_libraries(lapar_media PUBLIC opencv_core opencv_imgproc
  PRIVATE PkgConfig::FFMPEG Threads::Threads)

# ---- tracking: anchor/, tools/, motion/, stereo/ -> SceneState (no GL) ----
lapar_module_sources(TRACKING_SRCS tracking)
add_library(lapar_tracking STATIC ${TRACKING_SRCS})
lapar_unity(lapar_tracking)
target_link_libraries(lapar_tracking PUBLIC lapar_media opencv_video opencv_features2d
  opencv_calib3d opencv_tracking opencv_ml opencv_objdetect Eigen3::Eigen)

# ---- lesson: format/ (model, JSON), player/ (steps, triggers), draw/ (DrawList) (no GL) ----
lapar_module_sources(LESSON_SRCS lesson)
add_library(lapar_lesson STATIC ${LESSON_SRCS})
lapar_unity(lapar_lesson)
target_link_libraries(lapar_lesson PUBLIC lapar_tracking nlohmann_json::nlohmann_json)

# ---- render: gl/ (contexts, RAII objects), text/, models/ (glTF), compositor/ ----
include(cmake/EmbedShaders.cmake)
file(GLOB SHADER_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl)
lapar_embed_shaders(${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_shaders.cpp ${SHADER_FILES})
lapar_module_sources(RENDER_SRCS render)
add_library(lapar_render STATIC ${RENDER_SRCS} ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_shaders.cpp)
lapar_unity(lapar_render)
# tinygltf's and stb_image's implementation: defined before the first include, so on its own.
set_source_files_properties(render/models/gltf_tinygltf.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(lapar_render PUBLIC lapar_lesson PkgConfig::EPOXY glm::glm
  PRIVATE glfw OpenGL::EGL Freetype::Freetype Fontconfig::Fontconfig TinyGLTF::TinyGLTF
  PkgConfig::STB)

# ---- app/report: the training run's metrics JSON, plots and HTML report (no GL) ----
lapar_module_sources(REPORT_SRCS app/report)
add_library(lapar_report STATIC ${REPORT_SRCS})
lapar_unity(lapar_report)
target_link_libraries(lapar_report PUBLIC lapar_lesson)

# ---- app/session: the frame loop, lesson session and tip depth every front end shares ----
lapar_module_sources(SESSION_SRCS app/session)
add_library(lapar_session STATIC ${SESSION_SRCS})
lapar_unity(lapar_session)
target_link_libraries(lapar_session PUBLIC lapar_render lapar_report CLI11::CLI11 PRIVATE glfw)

# ---- app/synth: the synthetic box-trainer scene (rendered with GL) ----
lapar_module_sources(SYNTH_SRCS app/synth)
add_library(lapar_synth STATIC ${SYNTH_SRCS})
lapar_unity(lapar_synth)
target_link_libraries(lapar_synth PUBLIC lapar_render)

# ---- app/editor: lesson authoring and the marker picker (ImGui windows) ----
lapar_module_sources(EDITOR_SRCS app/editor)
add_library(lapar_editor STATIC ${EDITOR_SRCS})
lapar_unity(lapar_editor)
target_link_libraries(lapar_editor PUBLIC lapar_session PRIVATE PkgConfig::IMGUI glfw)

# ---- app/cli: the `lapar` command and its subcommands ----
lapar_module_sources(CLI_SRCS app/cli)
list(FILTER CLI_SRCS EXCLUDE REGEX ".*/main\\.cpp$")
add_library(lapar_cli STATIC ${CLI_SRCS})
# The library built last: in two halves, so the end of a build keeps two cores busy.
lapar_unity(lapar_cli 2)
target_link_libraries(lapar_cli PUBLIC lapar_session lapar_editor lapar_synth lapar_report
  PRIVATE glfw)
add_executable(lapar app/cli/main.cpp)
target_link_libraries(lapar PRIVATE lapar_cli)

if(LAPAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LAPAR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# libFuzzer target of the lesson parser (clang++ only; ./run test builds it in build-fuzz).
option(LAPAR_BUILD_FUZZ "Build the libFuzzer targets (needs -DCMAKE_CXX_COMPILER=clang++)" OFF)
if(LAPAR_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
