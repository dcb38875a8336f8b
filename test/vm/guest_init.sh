#!/bin/busybox sh
# /init of the CAN test guest (test/vm/run_vm_test.py builds the initramfs around it): loads CAN
# support, brings up vcan0 and a multicast loopback for LCM, runs candump, tp-platform and
# tp-vm-rig, then writes /out as a base64 tar.gz to the second serial port and powers off.
/bin/busybox --install -s /bin
export PATH=/usr/sbin:/usr/bin:/sbin:/bin
export LD_LIBRARY_PATH="$(cat /etc/tp/ld_library_path)"
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
mkdir -p /tmp /out
echo "TP_VM userspace $(cut -d' ' -f1 /proc/uptime)"

for m in $(cat /etc/tp/modules); do
  insmod "/lib/modules/tp/$m" || echo "TP_VM error: insmod $m failed"
done
# iproute2 by its path: busybox's shell prefers its own applets, and busybox's ip knows no vcan.
IP=/usr/sbin/ip
$IP link add dev vcan0 type vcan && $IP link set vcan0 up || echo "TP_VM error: no vcan0"
# LCM (udpm, ttl=0) on the loopback: multicast on lo and a route for the group.
$IP link set lo up
$IP link set lo multicast on
$IP route add 224.0.0.0/4 dev lo
echo "TP_VM vcan0 up $(cut -d' ' -f1 /proc/uptime)"

# LCM on lanes: the high-rate streams each on a port of their own, read without LCM's receive
# thread (README, "Lanes"): fewer wake-ups, which an emulated guest needs.
export TP_LCM_URL='udpm://239.255.76.67:7667?ttl=0&lanes=1'
# -D: keep going while vcan0 is down (candump exits by default), -r: a large receive buffer.
candump -D -d -L -r 4194304 vcan0 > /out/candump.log 2> /out/candump.err &
CANDUMP=$!
tp-platform --config /etc/tp/platform.yaml --max-overruns 1000000 > /out/platform.log 2>&1 &
PLATFORM=$!
head -1 /proc/stat > /out/cpu_before.txt
tp-vm-rig --can socketcan:vcan0 --ip $IP --out /out > /out/rig.log 2>&1
echo $? > /out/rig.rc
head -1 /proc/stat > /out/cpu_after.txt
for p in $PLATFORM $CANDUMP $(pidof tp-vm-rig); do cat /proc/$p/stat; done > /out/proc_stat.txt 2>&1
kill -TERM $PLATFORM
wait $PLATFORM
echo $? > /out/platform.rc
sleep 0.2
kill -INT $CANDUMP
wait $CANDUMP
$IP -s -d link show vcan0 > /out/link.txt 2>&1
cat /proc/net/can/stats > /out/can_stats.txt 2>&1
echo "TP_VM scenario done $(cut -d' ' -f1 /proc/uptime)"

tar -czf /tmp/out.tgz -C /out .
echo "TP_VM_RESULT_BEGIN" > /dev/ttyS1
base64 /tmp/out.tgz > /dev/ttyS1
echo "TP_VM_RESULT_END" > /dev/ttyS1
sync
echo "TP_VM results sent $(cut -d' ' -f1 /proc/uptime)"
poweroff -f
