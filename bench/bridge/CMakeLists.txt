# The cost of the authenticated link per datagram (tp-bridge), beside the plain datagram codec.
add_executable(bench_bridge bridge_bench.cpp)
target_link_libraries(bench_bridge PRIVATE tp::bridge benchmark::benchmark)
