# Google Benchmark micro-benchmarks of the parts of one closed-loop step (docs/performance.md).
#   cmake -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DAWQUAD_BUILD_BENCHMARKS=ON
#   cmake --build build/bench --target awquad_micro_bench && build/bench/bench/awquad_micro_bench
find_package(benchmark REQUIRED)
add_executable(awquad_micro_bench micro_bench.cpp)
target_link_libraries(awquad_micro_bench PRIVATE awquad::io benchmark::benchmark awquad_warnings)

# The accuracy of the controller's Euler-angle trigonometry (docs/performance.md).
add_executable(awquad_trig_accuracy trig_accuracy.cpp)
target_link_libraries(awquad_trig_accuracy PRIVATE awquad::math awquad_warnings)
