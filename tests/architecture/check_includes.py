#!/usr/bin/env python3
"""The module dependency rule, checked from the includes (docs/ARCHITECTURE.md).

Every quoted #include of the library code, the benchmarks and the tests names a module by its
path; an include from a module to one it may not use is an error, and so is a GL header in a
module that must not draw. Exit status 1 with one line per offending include, 0 when clean.

  check_includes.py [ROOT]        check the tree at ROOT (default: the repository)
  check_includes.py --self-test   check that an edge outside the graph is caught
"""
import os
import re
import sys
import tempfile

# Module -> the modules its code may include (itself always). The graph is one way:
# media <- tracking <- lesson <- render <- session <- front ends; report and store sit beside
# render (no GL), below the session that writes a run's outputs.
ALLOWED = {
    "media": set(),
    "tracking": {"media"},
    "lesson": {"media", "tracking"},
    "render": {"media", "lesson"},
    "store": {"media", "tracking", "lesson"},
    "report": {"media", "tracking", "lesson", "store"},
    "session": {"media", "tracking", "lesson", "render", "report", "store"},
    "synth": {"media", "tracking", "lesson", "render"},
    "editor": {"media", "tracking", "lesson", "render", "report", "store", "session"},
    "cli": {"media", "tracking", "lesson", "render", "report", "store", "session", "synth",
            "editor"},
}
NO_GL = {"media", "tracking", "lesson", "store", "report"}
GL_HEADER = re.compile(r'#include\s*<(epoxy/|GL/|GLES|EGL/|GLFW/|imgui)')
QUOTED = re.compile(r'#include\s*"([^"]+)"')
PREFIXES = [("app/session/", "session"), ("app/report/", "report"), ("app/synth/", "synth"),
            ("app/editor/", "editor"), ("app/cli/", "cli"), ("media/", "media"),
            ("tracking/", "tracking"), ("lesson/", "lesson"), ("render/", "render"),
            ("store/", "store"), ("bench/", "bench"), ("tests/", "tests")]


def module_of(path):
    for prefix, module in PREFIXES:
        if path.startswith(prefix):
            return module
    return None


def edge_problem(source, src_module, target):
    """Why `source` (in src_module) may not include `target`, or None."""
    dst_module = module_of(target)
    if dst_module is None:
        return "includes a path that names no module"
    if dst_module == src_module:
        return None
    if src_module == "tests":
        if dst_module != "editor":
            return None
        # The editor is for the tests that test it: a test named after the header it includes.
        stem = os.path.splitext(os.path.basename(target))[0]
        if os.path.basename(source).startswith(stem):
            return None
        return "is not the editor's test but includes the editor"
    if src_module == "bench":
        return "includes the editor" if dst_module == "editor" else None
    if dst_module in ALLOWED[src_module]:
        return None
    return f"{src_module} may not use {dst_module}"


def check(root):
    problems = []
    for top in ["media", "tracking", "lesson", "render", "store", "app", "bench", "tests"]:
        for folder, _, files in os.walk(os.path.join(root, top)):
            for name in sorted(files):
                if not name.endswith((".h", ".cpp")):
                    continue
                path = os.path.relpath(os.path.join(folder, name), root)
                module = module_of(path)
                if module is None:
                    problems.append(f"{path}: lies in no module folder")
                    continue
                problems += check_file(root, path, module)
    return problems


def check_file(root, path, module):
    problems = []
    with open(os.path.join(root, path), encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            quoted = QUOTED.match(line.strip())
            if quoted:
                why = edge_problem(path, module, quoted.group(1))
                if why:
                    problems.append(f"{path}:{number}: #include \"{quoted.group(1)}\": {why}")
            elif module in NO_GL and GL_HEADER.match(line.strip()):
                problems.append(f"{path}:{number}: {line.strip()}: {module} must not use GL")
    return problems


def self_test():
    """A tree with one edge outside the graph must fail, and without it must pass."""
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "render"))
        os.makedirs(os.path.join(root, "tracking"))
        with open(os.path.join(root, "tracking", "a.h"), "w") as f:
            f.write('#include "media/frame.h"\n')
        with open(os.path.join(root, "render", "b.cpp"), "w") as f:
            f.write('#include "lesson/draw/draw_list.h"\n')
        clean = check(root)
        with open(os.path.join(root, "render", "b.cpp"), "a") as f:
            f.write('#include "tracking/a.h"\n')
        dirty = check(root)
    ok = not clean and dirty == ['render/b.cpp:2: #include "tracking/a.h": render may not use tracking']
    print("self-test:", "caught the added edge" if ok else f"FAILED: clean={clean} dirty={dirty}")
    return 0 if ok else 1


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    problems = check(os.path.abspath(root))
    for p in problems:
        print(p)
    print(f"{len(problems)} include(s) outside the module graph")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
