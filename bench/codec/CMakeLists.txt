# Realistic contents of every message type (shared with bench/messaging) and the codec benchmark.
add_library(tp_bench_samples sample_messages.cpp)
add_library(tp::bench_samples ALIAS tp_bench_samples)
target_include_directories(tp_bench_samples PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_bench_samples PUBLIC tp::lcmtypes)

add_executable(bench_codec codec_bench.cpp)
target_link_libraries(bench_codec PRIVATE tp::bench_samples tp::runtime benchmark::benchmark)
