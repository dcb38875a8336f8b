# Fault tests of the whole loopback stack (kill -9 each process, master cut off, hostile floods).
# Multi-process and timing-sensitive: they run alone (SERIAL). LCM ports 7750-7757.
tp_add_gtest(fault_test SOURCES fault_test.cpp LIBS tp::runtime tp::estop_station TIMEOUT 400 LABELS faults SERIAL)
add_dependencies(fault_test tp-estop)
