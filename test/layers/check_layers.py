#!/usr/bin/env python3
"""Checks that the layers of tp hold (docs/ARCHITECTURE.md, "Layers").

Every folder of the tree belongs to one layer. A source file may include, and a folder's
CMakeLists.txt may link, only what its layer is allowed to use. Tests (`test/` folders, the
top-level `test/` and `bench/`) may use anything. Prints one line per broken rule naming the file,
the include or library and the rule, and exits 1; exits 0 when every edge is allowed.

  check_layers.py [--root DIR]     check the tree at DIR (default: this checkout)
  check_layers.py --self-test      plant one violation per rule in a scratch tree and check that
                                   each is reported (the check can fail)
"""
import argparse
import os
import re
import sys
import tempfile

# Folder -> layer. A folder missing here is itself an error: a new module says where it belongs.
FOLDERS = {
    "lcmtypes": "contract",
    "common/geometry": "maths",
    "common/kinematics": "maths",
    "common/platform": "maths",
    "common/tdpa": "maths",
    "common/tracking": "maths",
    "common/config": "config",
    "common/scenario": "config",
    "common/runtime": "runtime",
    "common/can": "runtime",
    "common/lcmreflect": "runtime",
    "common/testing": "runtime",
    "master/haptic_arm": "controller",
    "master/platform": "controller",
    "master/tracking": "controller",
    "teleoperator/teleop": "controller",
    "teleoperator/remote_model": "model",
    "master/arm_sim": "simulation",
    "master/wheel_sim": "simulation",
    "master/master_sim": "simulation",
    "teleoperator/remote_sim": "simulation",
    "teleoperator/remote_node": "node",
    "teleoperator/remote_app": "process",
}
TOOLS = "tools"  # every tools/<name> folder is one tool

COMMON = {"contract", "maths", "config", "runtime"}
# Layer -> layers it may use. Within a folder everything is allowed.
ALLOWED = {
    "contract": {"contract"},
    "maths": {"maths", "contract"},
    "config": {"config", "maths", "contract"},
    "runtime": COMMON,
    "model": COMMON,
    "controller": COMMON | {"model"},
    "simulation": COMMON | {"model", "simulation"},
    "node": COMMON | {"model"},
    "process": COMMON | {"model", "simulation", "node"},
    "tool": COMMON | {"model"},
}
# Edges that break the rules and are known, each with its reason; any other edge fails the check.
EXCEPTIONS = {
    ("tools/hmd_view", "teleoperator/remote_sim"): "tp-hmd-view reads scenes with tp::remote_scene "
    "(remote_sim's scene file reader without Bullet); it belongs in common/",
    ("tools/hmd_view", "tools/log"): "tp-hmd-view reads sessions with tp-log's reader; it belongs in common/",
    ("tools/hmd_view", "tools/report"): "tp-hmd-view uses tp-report's session and live view",
    ("tools/report", "tools/hmd_view"): "tp-report --video draws through tp-hmd-view",
}
WHY = {
    "contract": "the message contract depends on nothing",
    "maths": "maths uses only maths and the message contract: no YAML, no I/O, no transport",
    "config": "configuration loading uses only the maths it configures",
    "runtime": "common/ never uses a process or a tool",
    "model": "a model uses only common/",
    "controller": "a controller uses common/ and models, never a simulation or another controller",
    "simulation": "a simulation shares models with the controllers it stands in for, not their code",
    "node": "a robot's node (the safety around any robot) uses common/ and models, never a robot implementation",
    "process": "a process' composition root uses common/, the models, robot implementations and node of its site",
    "tool": "a tool uses only common/, the message contract and models, never a process or another tool",
}
# System headers the maths may not include (YAML, transport, logging, files, sockets).
MATHS_FORBIDDEN_SYSTEM = re.compile(
    r"^(yaml-cpp/|lcm/|spdlog/|fmt/|CLI/|fstream$|iostream$|filesystem$|sys/socket\.h$|"
    r"netinet/|arpa/|netdb\.h$|poll\.h$)")

SOURCE_ROOTS = ("lcmtypes", "common", "master", "teleoperator", "tools")  # build trees are not scanned
SOURCE_EXT = (".cpp", ".hpp", ".h", ".cc")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
LINK_BLOCK = re.compile(r"target_link_libraries\s*\(([^)]*)\)", re.S)
ADD_LIBRARY = re.compile(r"add_library\s*\(\s*(tp_\w+)")


def folder_of(rel):
    """'master/platform/x.cpp' -> 'master/platform'; None for tests and unowned files."""
    parts = rel.split("/")
    if parts[0] in ("test", "bench") or "test" in parts[:-1]:
        return None
    if parts[0] == "lcmtypes":
        return "lcmtypes"
    if len(parts) < 3:
        return None  # top-level files, tools/tp and other scripts at a root
    return "/".join(parts[:2])


def layer_of(folder):
    if folder in FOLDERS:
        return FOLDERS[folder]
    if folder.startswith(TOOLS + "/"):
        return "tool"
    return None


def site(folder):
    return folder.split("/")[0]


def check_edge(src, dst):
    """None if folder src may use folder dst, else the rule it breaks."""
    if src == dst or (src, dst) in EXCEPTIONS:
        return None
    a, b = layer_of(src), layer_of(dst)
    if b is None:
        return f"'{dst}' has no layer"
    if b not in ALLOWED[a]:
        return f"{a} -> {b}: {WHY[a]}"
    if a in ("controller", "simulation", "model", "node", "process") and b in ("model", "simulation", "node") \
            and site(src) != site(dst):
        return f"{site(src)} -> {site(dst)}: the two sites share only the message contract"
    return None


def include_target(inc):
    """Folder an include names, 'lcmtypes' for generated types, None for external headers."""
    parts = inc.split("/")
    if parts[0] == "tp" and len(parts) == 2:
        return "lcmtypes"
    if parts[0] in ("common", "master", "teleoperator", "tools") and len(parts) >= 3:
        return "/".join(parts[:2])
    return None


def scan(root):
    errors = []
    targets = {}  # tp::name -> folder
    cmake_files = []
    walk = [w for top in SOURCE_ROOTS for w in os.walk(os.path.join(root, top))]
    for dirpath, dirnames, filenames in walk:
        rel_dir = os.path.relpath(dirpath, root).replace(os.sep, "/")
        for name in sorted(filenames):
            rel = f"{rel_dir}/{name}"
            if name == "CMakeLists.txt":
                text = open(os.path.join(dirpath, name), encoding="utf-8", errors="replace").read()
                for m in ADD_LIBRARY.finditer(text):
                    owner = folder_of(rel) or "/".join(rel.split("/")[:2])
                    targets["tp::" + m.group(1)[3:]] = owner
                cmake_files.append((rel, text))
                continue
            if not name.endswith(SOURCE_EXT):
                continue
            src = folder_of(rel)
            if src is None:
                continue
            if layer_of(src) is None:
                errors.append(f"{rel}: folder '{src}' has no layer; add it to FOLDERS in "
                              f"test/layers/check_layers.py and to docs/ARCHITECTURE.md")
                continue
            with open(os.path.join(dirpath, name), encoding="utf-8", errors="replace") as f:
                for lineno, line in enumerate(f, 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    inc = m.group(2)
                    if m.group(1) == "<" or include_target(inc) is None:
                        if layer_of(src) == "maths" and MATHS_FORBIDDEN_SYSTEM.match(inc):
                            errors.append(f"{rel}:{lineno}: includes <{inc}>: {WHY['maths']}")
                        continue
                    why = check_edge(src, include_target(inc))
                    if why:
                        errors.append(f"{rel}:{lineno}: includes \"{inc}\": {why}")
    for rel, text in cmake_files:
        src = folder_of(rel)
        if src is None or layer_of(src) is None:
            continue
        # tp_add_gtest(... LIBS ...) lines are tests; only target_link_libraries of the module count.
        for m in LINK_BLOCK.finditer(text):
            lineno = text.count("\n", 0, m.start()) + 1
            for lib in re.findall(r"tp::\w+", m.group(1)):
                dst = targets.get(lib)
                if dst is None:
                    continue
                why = check_edge(src, dst)
                if why:
                    errors.append(f"{rel}:{lineno}: links {lib} (from {dst}): {why}")
    return errors


def self_test():
    """One planted violation per rule; each must be reported, and the clean tree must pass."""
    planted = {
        "common/kinematics/a.hpp": ('#include "common/config/config.hpp"\n', "maths -> config"),
        "common/platform/b.cpp": ("#include <yaml-cpp/yaml.h>\n", "includes <yaml-cpp/yaml.h>"),
        "common/config/c.cpp": ('#include "common/runtime/bus.hpp"\n', "config -> runtime"),
        "common/runtime/d.cpp": ('#include "master/platform/x.hpp"\n', "runtime -> controller"),
        "tools/log/e.cpp": ('#include "tools/launch/launcher.hpp"\n', "tool -> tool"),
        "tools/report/f.cpp": ('#include "master/master_sim/scenario.hpp"\n', "tool -> simulation"),
        "master/master_sim/g.cpp": ('#include "master/haptic_arm/haptic_arm_config.hpp"\n',
                                    "simulation -> controller"),
        "master/platform/h.cpp": ('#include "teleoperator/remote_model/robot_model.hpp"\n',
                                  "the two sites share only the message contract"),
        "teleoperator/teleop/j.cpp": ('#include "teleoperator/remote_node/remote_node.hpp"\n',
                                      "controller -> node"),
        "teleoperator/remote_node/k.cpp": ('#include "teleoperator/remote_sim/remote_sim.hpp"\n',
                                           "node -> simulation"),
        "master/newthing/i.cpp": ("", "folder 'master/newthing' has no layer"),
        "master/arm_sim/CMakeLists.txt": ("target_link_libraries(tp_arm_sim PUBLIC tp::haptic_arm)\n",
                                          "links tp::haptic_arm"),
    }
    fixtures = {
        "master/haptic_arm/CMakeLists.txt": "add_library(tp_haptic_arm x.cpp)\n",
        "common/kinematics/ok.cpp": '#include "common/geometry/geometry.hpp"\n#include "tp/x_t.hpp"\n',
        "master/master_sim/ok.cpp": '#include "master/arm_sim/arm_sim.hpp"\n',
        "teleoperator/remote_app/ok.cpp": '#include "teleoperator/remote_sim/remote_sim.hpp"\n'
                                          '#include "teleoperator/remote_node/remote_node.hpp"\n',
        "common/kinematics/test/ok_test.cpp": '#include "common/config/config.hpp"\n',
    }
    with tempfile.TemporaryDirectory() as root:
        def write(rel, text):
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w") as f:
                f.write(text)
        for rel, text in fixtures.items():
            write(rel, text)
        clean = scan(root)
        if clean:
            print("self-test: the clean scratch tree was flagged:\n  " + "\n  ".join(clean))
            return 1
        for rel, (text, _) in planted.items():
            write(rel, text)
        errors = scan(root)
    failed = 0
    for rel, (_, expect) in planted.items():
        hits = [e for e in errors if e.startswith(rel) and expect in e]
        if not hits:
            print(f"self-test: planted violation in {rel} ('{expect}') was not reported")
            failed = 1
    if len(errors) != len(planted):
        print(f"self-test: expected {len(planted)} reports, got {len(errors)}:\n  " + "\n  ".join(errors))
        failed = 1
    if not failed:
        print(f"self-test: all {len(planted)} planted violations reported, the clean tree passes")
    return failed


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default=os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..")))
    ap.add_argument("--self-test", action="store_true")
    args = ap.parse_args()
    if args.self_test:
        return self_test()
    errors = scan(args.root)
    for e in errors:
        print(e)
    if errors:
        print(f"{len(errors)} include(s)/link(s) break the layers (docs/ARCHITECTURE.md, 'Layers')")
        return 1
    print("layers hold")
    return 0


if __name__ == "__main__":
    sys.exit(main())
