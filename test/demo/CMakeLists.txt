# The main job end to end: tools/demo.sh (what `tools/tp demo` runs) on the short scenario with both
# strategies: every process of both sites, tp-launch, tp-log, tp-report.
tp_add_gtest(demo_test SOURCES demo_test.cpp LIBS yaml-cpp TIMEOUT 400 LABELS e2e SERIAL)
