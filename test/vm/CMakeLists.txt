# The wheel modules over real SocketCAN: a guest kernel with CAN (qemu, Debian's linux-image-amd64
# fetched by tools/tp setup into build/vm/) runs tp-platform and tp-vm-rig on vcan0, candump
# records the bus, and the host checks what came back (run_vm_test.py). Skips (exit 77) with the
# reason when qemu, the kernel or busybox is missing.
add_executable(tp-vm-rig vm_rig.cpp)
target_link_libraries(tp-vm-rig PRIVATE tp::wheel_sim tp::can tp::runtime tp_platform_test_support tp::estop_station)

add_test(NAME vm_socketcan
  COMMAND ${TP_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/run_vm_test.py
          --build ${CMAKE_BINARY_DIR} --source ${PROJECT_SOURCE_DIR}
          --out ${CMAKE_CURRENT_BINARY_DIR}/vm_socketcan)
set_tests_properties(vm_socketcan PROPERTIES LABELS vm SKIP_RETURN_CODE 77 TIMEOUT 240
  RUN_SERIAL TRUE)
