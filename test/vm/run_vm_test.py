#!/usr/bin/env python3
"""The wheel modules over real SocketCAN, in a VM.

Boots Debian's kernel (fetched by `tools/tp setup` into build/vm/kernel) in qemu with an initramfs
that holds busybox, tp-platform, tp-vm-rig, candump, iproute2, the shared libraries they need and
the kernel's CAN modules. In the guest (test/vm/guest_init.sh) tp-platform drives the simulated
wheel modules of tp-vm-rig over vcan0 while candump records the bus; the rig walks a short path
and injects a silent module and `ip link set vcan0 down`. The guest sends its results back as a
base64 tar.gz on its second serial port; this script then checks them against the wheel CAN
protocol (docs/can_protocol.md) and the documented reactions, and prints the measured figures.

Exit codes: 0 pass, 1 fail, 77 skipped (the reason is printed: no qemu, no kernel, ...).
KVM is used when /dev/kvm works and the guest reaches user space within --kvm-probe-s; otherwise
(nested virtualisation often stalls) qemu's emulation (TCG) runs it.
"""
import argparse
import base64
import io
import json
import lzma
import math
import os
import re
import shutil
import subprocess
import sys
import tarfile
import threading
import time
import zlib
from pathlib import Path

SKIP = 77

# The protocol as docs/can_protocol.md states it (written out here, not taken from the code).
SYNC_ID, STATUS_BASE, SETPOINT_BASE, HEARTBEAT_BASE = 0x080, 0x180, 0x200, 0x700
DLC = {SYNC_ID: 1, **{STATUS_BASE + n: 8 for n in range(1, 5)},
       **{SETPOINT_BASE + n: 6 for n in range(1, 5)}, **{HEARTBEAT_BASE + n: 1 for n in range(1, 5)}}
ANGLE_LSB, SPEED_LSB, ANGLE_MAX, SPEED_MAX = 1e-4, 1e-3, 3.1416, 5.0
RATE_HZ = 250.0            # config/platform.yaml rate_hz (the guest runs the defaults)
HEARTBEAT_HZ = 10.0
BITRATE = 1e6
BUS_LOAD_LIMIT = 0.60
STATUS_TIMEOUT_S = 0.04    # README "Safety": a module's STATUS stale after 40 ms: the platform stops
STOP_DECEL = 1.5           # config/platform.yaml controller.stop_decel [m/s^2]
MODULE_WATCHDOG_S = 0.1    # PlatformSimConfig setpoint_timeout_s: a module brakes without setpoints
DRIVE_TAU_S = 0.05         # PlatformSimConfig drive_time_constant_s: the modules' speed lag
AT_REST = 0.01             # [m/s]: slower counts as at rest (the lag decays exponentially)
FLAG_WHEEL_STALE, FLAG_STOPPED = 2, 256
# Timing is reported, not asserted (an emulated guest on a loaded host keeps no deadline): the
# checks assert what happened and in which order, and print each figure beside the documented one.


def log(msg):
    print(f"vm_socketcan: {msg}", flush=True)


def skip(reason):
    print(f"vm_socketcan: SKIPPED: {reason}", flush=True)
    sys.exit(SKIP)


# ---------------------------------------------------------------------------------------------
# Guest image


def find_kernel(build):
    root = Path(os.environ.get("TP_VM_KERNEL_DIR", build / "vm" / "kernel"))
    images = sorted(root.glob("boot/vmlinuz-*"))
    if not images:
        skip(f"no guest kernel in {root} (tools/tp setup fetches Debian's linux-image-amd64 there "
             "with apt-get download; or set TP_VM_KERNEL_DIR to an unpacked kernel package)")
    image = images[-1]
    version = image.name[len("vmlinuz-"):]
    modules = root / "lib" / "modules" / version
    if not (modules / "modules.order").exists():
        skip(f"kernel {version} in {root} has no modules (lib/modules/{version}/modules.order)")
    return image, version, modules


def extract_vmlinux(image, cache):
    """The uncompressed kernel from a bzImage, for qemu's PVH boot: decompressing the kernel in
    an emulated guest takes tens of seconds. None when the payload is not found."""
    if cache.exists() and cache.stat().st_mtime >= image.stat().st_mtime:
        return cache
    data = image.read_bytes()
    for magic, decompress in ((b"\xfd7zXZ\x00", lambda d: lzma.LZMADecompressor().decompress(d)),
                              (b"\x1f\x8b\x08", lambda d: zlib.decompressobj(31).decompress(d))):
        i = data.find(magic)
        if i < 0:
            continue
        try:
            out = decompress(data[i:])
        except (lzma.LZMAError, zlib.error):
            continue
        if out[:4] == b"\x7fELF":
            tmp = cache.with_suffix(".tmp")
            tmp.write_bytes(out)
            tmp.replace(cache)
            return cache
    return None


def module_closure(modules_dir, names):
    """Paths (relative to modules_dir) of the modules `names` and their dependencies, each after
    the modules it depends on (read from each module's .modinfo `depends=`; Debian's package has
    no modules.dep, depmod makes it at install)."""
    index = {}
    for line in (modules_dir / "modules.order").read_text().split():
        rel = line.strip()
        index[Path(rel).name[:-3].replace("-", "_")] = rel
    order = []

    def visit(name):
        key = name.replace("-", "_")
        if key not in index:
            raise RuntimeError(f"kernel module {name} not in {modules_dir}/modules.order")
        rel = index[key]
        if rel in order:
            return
        data = (modules_dir / rel).read_bytes()
        m = re.search(rb"depends=([^\x00]*)\x00", data)
        for dep in (m.group(1).decode().split(",") if m and m.group(1) else []):
            visit(dep)
        if rel not in order:
            order.append(rel)

    for n in names:
        visit(n)
    return order


def shared_libraries(program, env):
    """The shared libraries `program` loads (ldd), as absolute paths."""
    out = subprocess.run(["ldd", str(program)], capture_output=True, text=True, env=env)
    libs = []
    for line in out.stdout.splitlines():
        if "not found" in line:
            raise RuntimeError(f"{program}: {line.strip()} (ldd)")
        m = re.search(r"(/\S+) \(0x", line)
        if m:
            libs.append(m.group(1))
    return libs


def build_initramfs(args, version, modules_dir, stage, image_path):
    if stage.exists():
        shutil.rmtree(stage)
    for d in ("bin", "etc/tp", "lib/modules/tp", "proc", "sys", "dev", "tmp", "usr/bin"):
        (stage / d).mkdir(parents=True, exist_ok=True)
    busybox = shutil.which("busybox") or "/bin/busybox"
    programs = {
        "bin/busybox": Path(busybox),
        "usr/bin/tp-platform": args.build / "bin" / "tp-platform",
        "usr/bin/tp-vm-rig": args.build / "bin" / "tp-vm-rig",
        "usr/bin/candump": Path(shutil.which("candump") or "/usr/bin/candump"),
        "usr/sbin/ip": Path(shutil.which("ip", path="/usr/sbin:/sbin:/usr/bin:/bin") or "/sbin/ip"),
    }
    for dest, src in programs.items():
        if not src.exists():
            raise RuntimeError(f"{src} missing (build it / install it: tools/tp setup)")
    env = dict(os.environ)
    try:  # liblcm lives in the venv that runs this script
        import lcm
        lib = Path(lcm.__file__).resolve().parent.parent / "lib"
        env["LD_LIBRARY_PATH"] = f"{lib}:{env.get('LD_LIBRARY_PATH', '')}"
    except ImportError:
        pass
    lib_dirs = []
    for dest, src in programs.items():
        target = stage / dest
        target.parent.mkdir(parents=True, exist_ok=True)
        # Stripped copies: the debug info would triple what the guest has to unpack.
        if subprocess.run(["strip", "-o", str(target), str(src)], capture_output=True).returncode:
            shutil.copy2(src, target)
        target.chmod(0o755)
        for lib in shared_libraries(src, env):
            lt = stage / lib.lstrip("/")
            if not lt.exists():
                lt.parent.mkdir(parents=True, exist_ok=True)
                if subprocess.run(["strip", "--strip-debug", "-o", str(lt), str(Path(lib).resolve())],
                                  capture_output=True).returncode:
                    shutil.copy2(Path(lib).resolve(), lt)
            if str(Path(lib).parent) not in lib_dirs:
                lib_dirs.append(str(Path(lib).parent))
    (stage / "etc/tp/ld_library_path").write_text(":".join(lib_dirs) + "\n")
    mods = module_closure(modules_dir, ["can_raw", "vcan"])
    for rel in mods:
        shutil.copy2(modules_dir / rel, stage / "lib/modules/tp" / Path(rel).name)
    (stage / "etc/tp/modules").write_text("\n".join(Path(r).name for r in mods) + "\n")
    (stage / "etc/tp/platform.yaml").write_text(
        "# tp-platform in the CAN test guest: the defaults, on SocketCAN.\n"
        "can:\n  backend: socketcan\n  interface: vcan0\n")
    shutil.copy2(args.source / "test" / "vm" / "guest_init.sh", stage / "init")
    (stage / "init").chmod(0o755)
    with open(image_path, "wb") as out:
        files = subprocess.run(["find", "."], cwd=stage, capture_output=True, text=True).stdout
        subprocess.run(["cpio", "-o", "-H", "newc", "--quiet"], cwd=stage, input=files.encode(),
                       stdout=out, check=True)
    return mods


# ---------------------------------------------------------------------------------------------
# Running the guest


def kvm_usable():
    try:
        fd = os.open("/dev/kvm", os.O_RDWR)
        os.close(fd)
        return True
    except OSError:
        return False


def run_guest(qemu, kernel, initrd, accel, out_dir, deadline_s, userspace_deadline_s=None):
    """Boots the guest; returns (console lines with host times, results text, boot seconds to
    user space, total seconds) or None when user space was not reached within
    userspace_deadline_s."""
    results = out_dir / "ttyS1.txt"
    results.unlink(missing_ok=True)
    cmd = [qemu, "-nodefaults", "-no-user-config", "-m", "768", "-nic", "none", "-no-reboot",
           "-display", "none", "-monitor", "none", "-serial", "stdio",
           "-serial", f"file:{results}", "-kernel", str(kernel), "-initrd", str(initrd),
           "-append", "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init"]
    if accel == "kvm":
        cmd += ["-accel", "kvm", "-cpu", "host", "-smp", "2"]
    else:
        cmd += ["-accel", "tcg,thread=multi", "-smp", "2"]
    start = time.monotonic()
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT)
    lines, userspace = [], []

    def reader():
        for raw in proc.stdout:
            line = raw.decode(errors="replace").rstrip("\r\n")
            lines.append((time.monotonic() - start, line))
            if "TP_VM userspace" in line:
                userspace.append(time.monotonic() - start)

    t = threading.Thread(target=reader, daemon=True)
    t.start()
    try:
        while proc.poll() is None:
            elapsed = time.monotonic() - start
            if userspace_deadline_s is not None and not userspace and elapsed > userspace_deadline_s:
                proc.kill()
                proc.wait()
                return None
            if elapsed > deadline_s:
                proc.kill()
                proc.wait()
                t.join(2)
                raise RuntimeError(f"guest ({accel}) not done after {deadline_s:.0f} s; console:\n" +
                                   "\n".join(f"  {lt:6.2f} {l}" for lt, l in lines[-30:]))
            time.sleep(0.05)
    finally:
        if proc.poll() is None:
            proc.kill()
    t.join(2)
    total = time.monotonic() - start
    (out_dir / "console.txt").write_text("\n".join(f"{lt:7.2f} {l}" for lt, l in lines) + "\n")
    if proc.returncode != 0 and not userspace:
        skip(f"qemu ({accel}) cannot run here (exit code {proc.returncode}): " +
             " / ".join(l for _, l in lines[-5:]))
    text = results.read_text(errors="replace") if results.exists() else ""
    return lines, text, (userspace[0] if userspace else None), total


def unpack_results(text, out_dir):
    m = re.search(r"TP_VM_RESULT_BEGIN\s*(.*?)\s*TP_VM_RESULT_END", text, re.S)
    if not m:
        raise RuntimeError("the guest sent no results (see console.txt)")
    data = base64.b64decode(re.sub(r"\s+", "", m.group(1)))
    res = out_dir / "guest"
    if res.exists():
        shutil.rmtree(res)
    res.mkdir()
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as tar:
        tar.extractall(res)
    return res


# ---------------------------------------------------------------------------------------------
# Checks


def crc15(bits):
    crc = 0
    for b in bits:
        nxt = b ^ ((crc >> 14) & 1)
        crc = (crc << 1) & 0x7FFF
        if nxt:
            crc ^= 0x4599
    return crc


def frame_bits(can_id, data):
    """Length on the wire of a classic 11-bit data frame with its actual stuff bits, plus the
    3-bit interframe space."""
    bits = [0] + [(can_id >> (10 - i)) & 1 for i in range(11)] + [0, 0, 0]
    bits += [(len(data) >> (3 - i)) & 1 for i in range(4)]
    for byte in data:
        bits += [(byte >> (7 - i)) & 1 for i in range(8)]
    c = crc15(bits)
    bits += [(c >> (14 - i)) & 1 for i in range(15)]
    stuffed, run, prev = 0, 0, None
    for b in bits:
        if b == prev:
            run += 1
        else:
            run, prev = 1, b
        if run == 5:
            stuffed += 1
            prev, run = 1 - b, 1  # the stuff bit starts the next run
    return len(bits) + stuffed + 1 + 2 + 7 + 3


def worst_frame_bits(dlc):
    stuffed = 1 + 18 + 8 * dlc + 15
    return stuffed + (stuffed - 1) // 4 + 13


def documented_bus_load(rate_hz):
    cycle = 4 * worst_frame_bits(6) + worst_frame_bits(1) + 4 * worst_frame_bits(8)
    return (rate_hz * cycle + 4 * HEARTBEAT_HZ * worst_frame_bits(1)) / BITRATE


def i16(lo, hi):
    v = lo | (hi << 8)
    return v - 65536 if v >= 32768 else v


def parse_candump(path):
    frames = []
    for line in path.read_text().splitlines():
        m = re.match(r"\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)$", line.strip())
        if not m:
            continue
        data = bytes.fromhex(m.group(4))
        frames.append((float(m.group(1)), int(m.group(3), 16), data, len(m.group(3)) > 3))
    # In time order: vcan on two CPUs hands candump the frames of a sender that moved between
    # CPUs out of order now and then (each CPU has its own receive backlog; the kernel stamps the
    # frame when it is sent). On a real bus the wire orders them.
    frames.sort(key=lambda f: f[0])
    return frames


def read_events(path):
    ev = []
    for line in path.read_text().splitlines():
        t, _, what = line.partition(" ")
        ev.append((int(t) * 1e-6, what))
    return ev


def event_time(events, what):
    for t, w in events:
        if w == what:
            return t
    raise RuntimeError(f"event '{what}' missing from events.txt")


def read_rig(path):
    rows = []
    lines = path.read_text().splitlines()
    head = lines[0].split(",")
    for line in lines[1:]:
        v = line.split(",")
        if len(v) != len(head):
            continue
        r = dict(zip(head, v))
        for k in head:
            if k != "phase":
                r[k] = float(r[k])
        r["t"] = r["utime"] * 1e-6
        rows.append(r)
    return rows


class Checks:
    def __init__(self):
        self.failures, self.figures = [], {}

    def expect(self, ok, what):
        log(("ok:   " if ok else "FAIL: ") + what)
        if not ok:
            self.failures.append(what)


def check_frames(c, frames, events, accel):
    """IDs, lengths, payloads, cycle structure, rates and bus load."""
    c.expect(len(frames) > 1000, f"candump recorded {len(frames)} frames")
    bad_ids = sorted({f"{i:03X}" for _, i, d, ext in frames if ext or i not in DLC})
    c.expect(not bad_ids, f"only the protocol's identifiers on the bus (others: {bad_ids})")
    bad_dlc = sorted({f"{i:03X}#{d.hex()}" for _, i, d, _ in frames if i in DLC and len(d) != DLC[i]})
    c.expect(not bad_dlc, f"every frame has its type's length (wrong: {bad_dlc[:5]})")
    seen = {i for _, i, _, _ in frames}
    c.expect(seen == set(DLC), f"all 13 identifiers seen (missing: "
                               f"{sorted(f'{i:03X}' for i in set(DLC) - seen)})")
    bad_payload = []
    for t, i, d, _ in frames:
        if i in DLC and len(d) == DLC[i] and (SETPOINT_BASE < i <= SETPOINT_BASE + 4 or
                                               STATUS_BASE < i <= STATUS_BASE + 4):
            a, v = i16(d[0], d[1]), i16(d[2], d[3])
            if a == -32768 or v == -32768 or abs(a * ANGLE_LSB) > ANGLE_MAX + 5e-5 or \
                    abs(v * SPEED_LSB) > SPEED_MAX + 5e-4:
                bad_payload.append(f"{i:03X}#{d.hex()}")
            if SETPOINT_BASE < i and d[4] & ~0x01:
                bad_payload.append(f"{i:03X}#{d.hex()} (control bits)")
            if STATUS_BASE < i < SETPOINT_BASE and d[6] != 0:
                bad_payload.append(f"{i:03X}#{d.hex()} (fault bits)")
        elif HEARTBEAT_BASE < i <= HEARTBEAT_BASE + 4 and len(d) == 1 and d[0] != 0x05:
            bad_payload.append(f"{i:03X}#{d.hex()} (not operational)")
    c.expect(not bad_payload, f"payloads in range, no reserved value, no undefined bit "
                              f"(bad: {bad_payload[:5]})")

    # Cycle structure: between two SYNCs the four SETPOINTs of the cycle, each with the SYNC's
    # counter; the counter counts up by one (the cycles while the link is down are not sent).
    down = (event_time(events, "link_down"), event_time(events, "link_up done"))
    syncs = [(t, d[0], k) for k, (t, i, d, _) in enumerate(frames) if i == SYNC_ID and len(d) == 1]
    broken, gaps = 0, 0
    for n, (t, counter, k) in enumerate(syncs):
        if n == 0:
            continue
        cycle = [f for f in frames[syncs[n - 1][2] + 1:k] if SETPOINT_BASE < f[1] <= SETPOINT_BASE + 4]
        spans_down = syncs[n - 1][0] <= down[1] and t >= down[0]  # its SYNC was refused
        if not spans_down and (
                sorted(f[1] for f in cycle) != list(range(SETPOINT_BASE + 1, SETPOINT_BASE + 5)) or
                any(f[2][5] != counter for f in cycle)):
            broken += 1
        if counter != (syncs[n - 1][1] + 1) % 256 and not down[0] <= t <= down[1] + 0.5:
            gaps += 1
    c.expect(broken == 0, f"between two SYNCs the four SETPOINTs of the cycle, with its counter "
                          f"({broken} of {len(syncs)} cycles not)")
    c.expect(gaps == 0, f"SYNC counters count up by one ({gaps} jumps outside the link-down)")
    # A STATUS answers a SYNC that was sent: its counter is that of a SYNC of the last 100 ms (the
    # modules' watchdog; a late module answers the SYNCs it missed with its latest counter) or of
    # the next one in the capture (the time stamps of two senders on two CPUs may be out by a few
    # microseconds). Around the link going down and up (+0.5 s) the cycles are not sent, so the
    # answers there are not judged.
    mismatched, statuses, n = 0, 0, 0
    for t, i, d, _ in frames:
        if i == SYNC_ID:
            n += 1
        elif STATUS_BASE < i <= STATUS_BASE + 4 and n and not down[0] <= t <= down[1] + 0.5:
            statuses += 1
            recent = [s[1] for s in syncs[:n + 1] if s[0] >= t - 0.1]
            mismatched += d[7] not in recent + [syncs[n - 1][1]]
    c.expect(mismatched == 0, f"every STATUS answers one of the latest SYNCs ({mismatched} of "
                              f"{statuses} do not)")

    # Rates over the steady part (from the first walk to the silent module).
    t0, t1 = event_time(events, "phase walk"), event_time(events, "silent FL")
    win = [f for f in frames if t0 <= f[0] < t1]
    span = t1 - t0
    rate = lambda ids: sum(1 for f in win if f[1] in ids) / span
    sync_hz = rate({SYNC_ID})
    c.figures["sync_rate_hz"] = round(sync_hz, 1)
    c.figures["setpoint_rate_hz_per_module"] = [round(rate({SETPOINT_BASE + n}), 1) for n in range(1, 5)]
    c.figures["status_rate_hz_per_module"] = [round(rate({STATUS_BASE + n}), 1) for n in range(1, 5)]
    c.figures["heartbeat_rate_hz_per_module"] = [round(rate({HEARTBEAT_BASE + n}), 2) for n in range(1, 5)]
    # The cycle rate is the platform's loop, a matter of CPU: a guest (emulated, on a loaded host)
    # may not keep 250 Hz; the figure says how much it kept. Never faster: the bus budget assumes
    # it. The frames per cycle are the protocol's and are checked exactly above and here.
    c.expect(sync_hz < 1.02 * RATE_HZ, f"SYNC at {sync_hz:.1f} Hz, not above the documented "
                                       f"{RATE_HZ:.0f} Hz")
    if sync_hz < 0.9 * RATE_HZ:
        log(f"note: the guest ({accel}) kept {100 * sync_hz / RATE_HZ:.0f} % of the "
            f"{RATE_HZ:.0f} Hz cycle (CPU-bound)")
    for n in range(1, 5):
        sp, st, hb = rate({SETPOINT_BASE + n}), rate({STATUS_BASE + n}), rate({HEARTBEAT_BASE + n})
        c.expect(abs(sp - sync_hz) < 0.02 * sync_hz and abs(st - sync_hz) < 0.05 * sync_hz,
                 f"module {n}: SETPOINT {sp:.1f} Hz, STATUS {st:.1f} Hz (one each per cycle)")
        c.expect(0.3 * HEARTBEAT_HZ < hb < 1.05 * HEARTBEAT_HZ,
                 f"module {n}: HEARTBEAT {hb:.2f} Hz (documented {HEARTBEAT_HZ:.0f} Hz; not above)")

    # Bus load in 1 s windows: the actual bits (with the real stuff bits) and the worst case.
    worst_doc = documented_bus_load(RATE_HZ)
    loads, worst_loads = [], []
    w = t0
    while w + 1.0 <= t1:
        sel = [f for f in win if w <= f[0] < w + 1.0]
        loads.append(sum(frame_bits(i, d) for _, i, d, _ in sel) / BITRATE)
        worst_loads.append(sum(worst_frame_bits(len(d)) for _, i, d, _ in sel) / BITRATE)
        w += 1.0
    c.figures["bus_load_actual_max"] = round(max(loads), 4) if loads else None
    c.figures["bus_load_worstcase_max"] = round(max(worst_loads), 4) if worst_loads else None
    c.figures["bus_load_documented"] = round(worst_doc, 4)
    c.expect(bool(loads) and max(worst_loads) <= worst_doc * 1.1 and max(worst_loads) < BUS_LOAD_LIMIT,
             f"bus load {100 * max(loads):.1f} % (worst case of these frames "
             f"{100 * max(worst_loads):.1f} %) within the documented {100 * worst_doc:.1f} % "
             f"at {RATE_HZ:.0f} Hz and the {100 * BUS_LOAD_LIMIT:.0f} % limit" if loads else
             "bus load measured")


def first(rows, t_from, pred):
    for r in rows:
        if r["t"] >= t_from and pred(r):
            return r
    return None


def setpoint_speeds(frames):
    """(time of SYNC, [speeds of the cycle's four setpoints])."""
    cycles, current = [], {}
    for t, i, d, _ in frames:
        if SETPOINT_BASE < i <= SETPOINT_BASE + 4 and len(d) == 6:
            current[i] = i16(d[2], d[3]) * SPEED_LSB
        elif i == SYNC_ID:
            cycles.append((t, [current.get(SETPOINT_BASE + n, 0.0) for n in range(1, 5)]))
            current = {}
    return cycles


def check_drive(c, rows, events):
    t_walk, t_silent = event_time(events, "phase walk"), event_time(events, "phase silent")
    start = first(rows, t_walk, lambda r: True)
    settled = [r for r in rows if r["t"] < t_silent][-1]
    walked = settled["x"] - start["x"]
    c.figures["path_walked_m"] = round(walked, 3)
    c.figures["platform_estimate_error_m"] = round(abs(settled["ps_x"] - settled["x"]), 4)
    c.expect(0.3 < walked < 0.5, f"the platform drove {walked:.3f} m along the operator's 0.4 m")
    c.expect(abs(settled["ps_x"] - settled["x"]) < 0.02,
             f"its PLATFORM_STATE estimate ends {abs(settled['ps_x'] - settled['x']) * 1000:.1f} mm "
             "from the true pose")
    top = max(r["speed"] for r in rows if t_walk <= r["t"] < t_silent)
    c.figures["top_speed_mps"] = round(top, 3)
    c.expect(0.1 < top < 0.8, f"top speed {top:.3f} m/s (the operator walks 0.2 m/s)")


def check_silent(c, rows, frames, events):
    t = event_time(events, "silent FL")
    fl = [f[0] for f in frames if f[1] in (STATUS_BASE + 1, HEARTBEAT_BASE + 1)]
    after = [x for x in fl if t + 0.02 < x < event_time(events, "answering FL")]
    c.expect(not after, f"module FL silent on the bus after the fault ({len(after)} frames)")
    last_fl = max(x for x in fl if x <= t + 0.02)
    moving = [r for r in rows if r["t"] < t][-1]
    c.expect(moving["speed"] > 0.05, f"moving at {moving['speed']:.3f} m/s when FL went silent")
    flagged = first(rows, t, lambda r: int(r["ps_flags"]) & FLAG_WHEEL_STALE)
    cycles = [cy for cy in setpoint_speeds(frames) if cy[0] >= t]
    zero = next((cy for cy in cycles if all(abs(v) < 1e-9 for v in cy[1])), None)
    rest = first(rows, t, lambda r: r["speed"] < AT_REST)
    c.expect(flagged is not None and zero is not None and rest is not None,
             "the platform flagged the module, commanded zero speed and came to rest")
    if not (flagged and zero and rest):
        return
    detect = flagged["ps_utime"] * 1e-6 - last_fl
    cmd_zero = zero[0] - last_fl
    at_rest = rest["t"] - last_fl
    v = moving["speed"]
    c.figures["silent_detect_s"] = round(detect, 4)
    c.figures["silent_zero_setpoints_s"] = round(cmd_zero, 4)
    c.figures["silent_at_rest_s"] = round(at_rest, 4)
    t_ans = event_time(events, "answering FL")
    c.expect(detect >= STATUS_TIMEOUT_S - 2 / RATE_HZ and rest["t"] < t_ans,
             f"silent module flagged {1000 * detect:.0f} ms after its last frame (documented: stale "
             f"after {1000 * STATUS_TIMEOUT_S:.0f} ms, not sooner), zero speed on the bus after "
             f"{1000 * cmd_zero:.0f} ms (stale time + controlled stop from {v:.2f} m/s at "
             f"{STOP_DECEL} m/s^2: {1000 * (STATUS_TIMEOUT_S + v / STOP_DECEL):.0f} ms), at rest "
             f"after {1000 * at_rest:.0f} ms, all while it was silent")
    stopped = [r for r in rows if rest["t"] + 0.3 <= r["t"] < t_ans]
    c.expect(max(r["speed"] for r in stopped) < 1e-3 if stopped else False,
             "the platform stays at rest while the module is silent")


def check_link_down(c, rows, frames, events, guest):
    # `ip link set vcan0 down` takes effect between the rig's two events; the last frame before
    # the second one marks the moment.
    t_cmd, t_done = event_time(events, "link_down"), event_time(events, "link_down done")
    t_up = event_time(events, "link_up")
    t_down = max(f[0] for f in frames if f[0] <= t_done)
    c.figures["link_down_command_s"] = round(t_done - t_cmd, 3)
    during = [f for f in frames if t_done < f[0] < t_up]
    c.expect(not during, f"no frame on vcan0 while it is down ({len(during)})")
    moving = [r for r in rows if r["t"] < t_down][-1]
    c.expect(moving["speed"] > 0.05, f"moving at {moving['speed']:.3f} m/s at the link down")
    flagged = first(rows, t_down, lambda r: int(r["ps_flags"]) & FLAG_WHEEL_STALE)
    rest = first(rows, t_down, lambda r: r["speed"] < AT_REST)
    c.expect(flagged is not None and rest is not None, "the platform flagged the bus and came to rest")
    if flagged and rest:
        detect = flagged["ps_utime"] * 1e-6 - t_down
        at_rest = rest["t"] - t_down
        c.figures["link_down_detect_s"] = round(detect, 4)
        c.figures["link_down_at_rest_s"] = round(at_rest, 4)
        v = moving["speed"]
        bound = MODULE_WATCHDOG_S + DRIVE_TAU_S * math.log(max(v, AT_REST) / AT_REST)
        c.expect(rest["t"] < t_up and flagged["ps_utime"] * 1e-6 < t_up,
                 f"link down flagged after {1000 * detect:.0f} ms (the next cycle: "
                 f"{1000 / RATE_HZ:.0f} ms), below {AT_REST} m/s after {1000 * at_rest:.0f} ms (the "
                 f"modules' watchdog {1000 * MODULE_WATCHDOG_S:.0f} ms + their speed lag from "
                 f"{v:.2f} m/s: {1000 * bound:.0f} ms), both while it was down")
    statuses = [w for _, w in events if w.startswith("platform_status") and t_down <= _ <= t_up + 1]
    said = [s for s in statuses if "vcan0" in s and "down" in s]
    c.expect(bool(said), f"TP_HEARTBEAT says the interface is down: {said[:1] or statuses[:3]}")
    plog = (guest / "platform.log").read_text(errors="replace")
    c.expect(re.search(r"error.*socketcan:vcan0: interface is down", plog) is not None,
             "tp-platform logs one error naming vcan0 and the fix")
    c.expect("works again" in plog, "tp-platform logs that the bus works again after link up")
    c.expect((guest / "platform.rc").read_text().strip() == "0",
             f"tp-platform exits cleanly on SIGTERM (exit code {(guest / 'platform.rc').read_text().strip()})")
    c.expect("stopped" in plog.splitlines()[-1] if plog.strip() else False,
             "its last line reports the stop")


def check(guest, figures_path, accel):
    c = Checks()
    rig_rc = (guest / "rig.rc").read_text().strip()
    c.expect(rig_rc == "0", f"tp-vm-rig ran its whole script (exit {rig_rc})" + (
        "" if rig_rc == "0" else f"; rig.log:\n{(guest / 'rig.log').read_text(errors='replace')[-1500:]}"))
    events = read_events(guest / "events.txt")
    rows = read_rig(guest / "rig.csv")
    frames = parse_candump(guest / "candump.log")
    try:
        check_frames(c, frames, events, accel)
        check_drive(c, rows, events)
        check_silent(c, rows, frames, events)
        check_link_down(c, rows, frames, events, guest)
    except RuntimeError as e:
        c.expect(False, str(e))
    figures_path.write_text(json.dumps(c.figures, indent=1) + "\n")
    return c


# ---------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", type=Path, required=True)
    ap.add_argument("--source", type=Path, required=True)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--accel", choices=["auto", "kvm", "tcg"], default=os.environ.get("TP_VM_ACCEL", "auto"))
    ap.add_argument("--kvm-probe-s", type=float, default=8.0,
                    help="KVM must reach user space within this [s], else TCG")
    ap.add_argument("--deadline-s", type=float, default=170.0)
    ap.add_argument("--check-only", action="store_true", help="check the results of the last run")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.check_only:
        c = check(args.out / "guest", args.out / "figures.json", args.accel)
        return 1 if c.failures else 0

    qemu = shutil.which("qemu-system-x86_64")
    if not qemu:
        skip("qemu-system-x86_64 not installed (Debian: qemu-system-x86; tools/tp setup installs it)")
    for tool in ("cpio", "busybox", "candump", "ldd", "strip"):
        if not shutil.which(tool) and not (tool == "busybox" and Path("/bin/busybox").exists()):
            skip(f"{tool} not installed (tools/tp setup installs busybox-static, cpio, can-utils)")
    image, version, modules_dir = find_kernel(args.build)
    t0 = time.monotonic()
    cache = args.build / "vm"
    cache.mkdir(exist_ok=True)
    kernel = extract_vmlinux(image, cache / f"vmlinux-{version}") or image
    initrd = args.out / "initramfs.cpio"
    mods = build_initramfs(args, version, modules_dir, args.out / "root", initrd)
    log(f"kernel {version} ({kernel.name}), initramfs {initrd.stat().st_size / 1e6:.1f} MB with "
        f"modules {', '.join(Path(m).name for m in mods)}; built in {time.monotonic() - t0:.1f} s")

    run = None
    accel = args.accel
    if accel in ("auto", "kvm") and kvm_usable():
        run = run_guest(qemu, kernel, initrd, "kvm", args.out, args.deadline_s,
                        args.kvm_probe_s if accel == "auto" else None)
        if run is None:
            log(f"KVM did not reach user space within {args.kvm_probe_s:.0f} s (nested "
                "virtualisation?): emulating (TCG)")
            accel = "tcg"
        else:
            accel = "kvm"
    elif accel == "kvm":
        skip("--accel kvm but /dev/kvm cannot be opened")
    if run is None:
        accel = "tcg"
        run = run_guest(qemu, kernel, initrd, "tcg", args.out, args.deadline_s)
    lines, text, userspace_s, total_s = run
    for lt, l in lines:
        if "TP_VM" in l:
            log(f"guest {lt:6.2f} s: {l}")
    guest = unpack_results(text, args.out)
    c = check(guest, args.out / "figures.json", accel)
    c.figures.update(accel=accel, boot_to_userspace_s=round(userspace_s or -1, 2),
                     guest_run_s=round(total_s, 2))
    (args.out / "figures.json").write_text(json.dumps(c.figures, indent=1) + "\n")
    log(f"figures: {json.dumps(c.figures)}")
    log(f"{accel}: user space after {userspace_s:.1f} s, guest done after {total_s:.1f} s; results in "
        f"{args.out}")
    if c.failures:
        log(f"{len(c.failures)} check(s) failed")
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except RuntimeError as e:
        print(f"vm_socketcan: FAILED: {e}", flush=True)
        sys.exit(1)
