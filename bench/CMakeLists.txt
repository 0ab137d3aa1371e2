# Benchmarks and accuracy evaluations. Shell scripts here drive the lapar binary against peers
# (ffmpeg); C++ micro-benchmarks use Google Benchmark.
find_package(benchmark QUIET)
file(GLOB BENCH_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(benchmark_FOUND AND BENCH_SRCS)
  foreach(src IN LISTS BENCH_SRCS)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE lapar_app benchmark::benchmark benchmark::benchmark_main)
  endforeach()
endif()
