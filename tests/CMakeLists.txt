# Test tiers (labels): unit tests need nothing; "gl" tests need an EGL context (Mesa llvmpipe);
# "window" tests need an X display (run under xvfb-run); "integration" tests run the lapar binary.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB SUPPORT_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(lapar_test_support STATIC ${SUPPORT_SRCS})
target_include_directories(lapar_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(lapar_test_support PUBLIC lapar_media opencv_imgcodecs GTest::gtest GTest::gmock)
target_compile_definitions(lapar_test_support PUBLIC
  LAPAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LAPAR_BINARY_DIR="${PROJECT_BINARY_DIR}")

# One executable per folder: tests/<dir>/*.cpp -> lapar_<dir>_tests, labelled <label>,
# linked with the module libraries named after the label.
function(lapar_test_suite dir label)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  set(target lapar_${dir}_tests)
  add_executable(${target} ${srcs})
  target_link_libraries(${target} PRIVATE lapar_test_support ${ARGN} GTest::gtest_main)
  if(label STREQUAL "integration")
    add_dependencies(${target} lapar)
  endif()
  gtest_discover_tests(${target}
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${label} TIMEOUT 600)
endfunction()

lapar_test_suite(media unit lapar_media)
lapar_test_suite(tracking unit lapar_tracking)
lapar_test_suite(lesson unit lapar_lesson)
lapar_test_suite(render gl lapar_render)
lapar_test_suite(window window lapar_render)
lapar_test_suite(app integration lapar_cli)
# The tips integration test draws its stereo instruments with the tracking tests' scenes.
target_sources(lapar_app_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tracking/tool_test_scenes.cpp)

# The window tests drive their window with synthetic X input (XTest) on the Xvfb display.
# The marker picker's test draws banded instruments with the tracking tests' scenes and reads
# the marker file it wrote.
if(TARGET lapar_window_tests)
  target_link_libraries(lapar_window_tests PRIVATE X11 Xtst lapar_tracking lapar_cli)
  target_sources(lapar_window_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tracking/tool_test_scenes.cpp)
endif()

# The module dependency rule (docs/ARCHITECTURE.md), read from every include; the self-test
# shows that the checker catches an edge added outside the graph.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Architecture.IncludesFollowTheModuleGraph
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_includes.py
  ${PROJECT_SOURCE_DIR})
add_test(NAME Architecture.AnEdgeOutsideTheGraphIsCaught
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_includes.py
  --self-test)
set_tests_properties(Architecture.IncludesFollowTheModuleGraph
  Architecture.AnEdgeOutsideTheGraphIsCaught PROPERTIES LABELS unit)

# Library functions stay short (brace matching on the sources); the self-test shows that a long
# function in a temporary file is caught.
add_test(NAME Architecture.LibraryFunctionsAreShort
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/architecture/long_functions.py
  --max 80 --root ${PROJECT_SOURCE_DIR} tracking lesson render media app)
add_test(NAME Architecture.ALongFunctionIsCaught
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/architecture/long_functions.py
  --self-test)
set_tests_properties(Architecture.LibraryFunctionsAreShort Architecture.ALongFunctionIsCaught
  PROPERTIES LABELS unit)

# docs/BENCHMARKS.md is generated from bench/results/*.json by bench/benchmarks_doc.py; the
# self-test changes one figure in a copy of the results and expects the check to fail.
add_test(NAME Benchmarks.DocMatchesResults
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/bench/benchmarks_doc.py --check)
add_test(NAME Benchmarks.AChangedFigureIsCaught
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/bench/benchmarks_doc.py --self-test)
set_tests_properties(Benchmarks.DocMatchesResults Benchmarks.AChangedFigureIsCaught
  PROPERTIES LABELS unit)
