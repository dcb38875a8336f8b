#!/usr/bin/env python3
"""Checks that no function of tp is longer than a screen (docs/ARCHITECTURE.md, "Function length").

Every C++ function outside tests may be at most MAX_LINES lines long, counted as lizard counts
its "length": from the line of its signature to the line of its closing brace. Tests (`test/`
folders and the top-level `test/`) and build trees (a folder holding CMakeCache.txt, --build-dir)
are not scanned. Prints one line per longer function naming file:line, the function and its length,
with how to fix it, and exits 1; exits 0 when every function fits.

  check_function_length.py [--root DIR] [--paths P ...]  check the tree at DIR (default: this
                                                         checkout), or only the folders/files P
  check_function_length.py --self-test                   plant a function one line too long in a
                                                         scratch tree and check that it is reported
                                                         (and that one of exactly the limit is not)
"""
import argparse
import os
import sys
import tempfile

MAX_LINES = 60
SOURCE_EXT = (".cpp", ".cc", ".cxx", ".hpp", ".h", ".hh")
HOW_TO_FIX = (
    "split each into stages with names that say what they do (a struct for the state they share, "
    "a function per stage), each at most {max} lines; behaviour unchanged")

try:
    import lizard
except ImportError:
    lizard = None


def skipped_dir(path, name, build_dirs):
    """Test folders, hidden folders (.git, .venv) and build trees are not scanned."""
    return (name == "test" or name.startswith(".") or os.path.realpath(path) in build_dirs
            or os.path.isfile(os.path.join(path, "CMakeCache.txt")))


def source_files(root, paths, build_dirs):
    for top in paths or ["."]:
        start = os.path.normpath(os.path.join(root, top))
        if os.path.isfile(start):
            if start.endswith(SOURCE_EXT):
                yield start
            continue
        if not os.path.isdir(start):
            raise SystemExit(f"check_function_length: {top}: no such file or folder under {root}")
        for dirpath, dirnames, filenames in os.walk(start):
            dirnames[:] = sorted(d for d in dirnames
                                 if not skipped_dir(os.path.join(dirpath, d), d, build_dirs))
            for name in sorted(filenames):
                if name.endswith(SOURCE_EXT):
                    yield os.path.join(dirpath, name)


def scan(root, paths=None, build_dirs=(), max_lines=MAX_LINES):
    """One line per function longer than max_lines: 'file:line: name is N lines (limit M)'."""
    build = {os.path.realpath(b) for b in build_dirs}
    errors = []
    for path in source_files(root, paths, build):
        rel = os.path.relpath(path, root).replace(os.sep, "/")
        if rel.split("/")[0] == "test" or "/test/" in f"/{rel}":
            continue  # a file named explicitly inside a test folder
        info = lizard.analyze_file(path)
        for f in info.function_list:
            if f.length > max_lines:
                errors.append(f"{rel}:{f.start_line}: {f.name} is "
                              f"{f.length} lines (limit {max_lines})")
    return errors


def function(name, lines):
    """C++ text of a function `name` exactly `lines` lines long (signature to closing brace)."""
    body = "".join(f"  x += {k};\n" for k in range(lines - 3))
    return f"int {name}(int x) {{\n{body}  return x;\n}}\n"


def self_test():
    """A 61-line function is reported with its file, line, name and length; a 60-line one, the
    same in a test folder and in a build tree are not."""
    with tempfile.TemporaryDirectory() as root:
        def write(rel, text):
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w") as f:
                f.write(text)
        write("common/a/fits.cpp", "// a file\n" + function("Fits", MAX_LINES))
        write("tools/b/test/b_test.cpp", function("LongTest", 3 * MAX_LINES))
        write("test/c/c_test.cpp", function("LongTopLevelTest", 3 * MAX_LINES))
        write("build/CMakeCache.txt", "")
        write("build/gen/generated.cpp", function("Generated", 3 * MAX_LINES))
        clean = scan(root)
        if clean:
            print("self-test: the clean scratch tree (a 60-line function) was flagged:\n  " +
                  "\n  ".join(clean))
            return 1
        write("master/d/long.cpp", "// a file\n\n" + function("TooLong", MAX_LINES + 1))
        errors = scan(root)
        only = scan(root, paths=["common"])
    expect = f"master/d/long.cpp:3: TooLong is {MAX_LINES + 1} lines (limit {MAX_LINES})"
    if errors != [expect]:
        print(f"self-test: expected exactly ['{expect}'], got {errors}")
        return 1
    if only:
        print(f"self-test: --paths common reported a function outside it: {only}")
        return 1
    print(f"self-test: the planted {MAX_LINES + 1}-line function is reported ({expect}); "
          f"a {MAX_LINES}-line one, tests and build trees pass")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default=os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..")))
    ap.add_argument("--paths", nargs="+", help="only these folders or files (relative to --root)")
    ap.add_argument("--build-dir", action="append", default=[], help="a build tree not to scan")
    ap.add_argument("--self-test", action="store_true")
    args = ap.parse_args()
    if lizard is None:
        print(f"check_function_length: lizard is not installed for {sys.executable}; "
              "run tools/tp setup (it installs the pinned lizard into .venv)")
        return 1
    if args.self_test:
        return self_test()
    errors = scan(args.root, args.paths, args.build_dir)
    for e in errors:
        print(e)
    if errors:
        print(f"{len(errors)} function(s) longer than {MAX_LINES} lines (docs/ARCHITECTURE.md, "
              f"'Function length'): " + HOW_TO_FIX.format(max=MAX_LINES))
        return 1
    print(f"every function is at most {MAX_LINES} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
