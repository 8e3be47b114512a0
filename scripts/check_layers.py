#!/usr/bin/env python3
"""Checks the project's layering: every `#include "folder/..."` and every CMake link of a
project library against the table in scripts/layers.txt, and that every compute shader is a
triple (shaders/X.comp, its host wrapper kernels/X.h and .cpp, its oracle reference/X.h and .cpp).
Prints each violation as `file:line: what` and exits 1 when there is one, 0 when there is none,
2 on a bad table.

    scripts/check_layers.py [ROOT]   (ROOT: the source tree, by default this script's parent's)
"""
import pathlib
import re
import sys

SOURCES = {".h", ".hpp", ".cpp", ".cc", ".comp", ".glsl"}
INCLUDE = re.compile(r'^\s*#\s*include\s+([<"])([^>"]+)[>"]')
LINK = re.compile(r"target_link_libraries\s*\(\s*(\S+)([^)]*)\)", re.S)
PROJECT_TARGET = re.compile(r"^(stepmap_[a-z_]+|shader_[a-z_0-9]+)$")


def read_table(path):
    folders, system = {}, {}
    for number, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.split("#", 1)[0].strip() if not raw.lstrip().startswith("#") else ""
        if not line:
            continue
        if ":" not in line:
            sys.exit(f"{path}:{number}: not `folder: folders`: {raw!r}")
        key, allowed = line.split(":", 1)
        names = set(allowed.split())
        (system if key.startswith("<") else folders)[key.strip()] = names
    return folders, system


def allowed(folders, source, target):
    rule = folders.get(source)
    return rule is None or "*" in rule or target == source or target in rule


def target_folder(root, name):
    """The folder whose CMakeLists.txt defines a project target (shader_* are shaders/)."""
    if name.startswith("shader_"):
        return "shaders"
    folder = name[len("stepmap_"):]
    return folder if (root / folder).is_dir() else None


def check(root):
    folders, system = read_table(root / "scripts" / "layers.txt")
    problems = []
    for folder in sorted(folders):
        base = root / folder
        if not base.is_dir():
            continue
        for path in sorted(base.rglob("*")):
            if path.suffix not in SOURCES or not path.is_file():
                continue
            rel = path.relative_to(root)
            for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                kind, header = m.groups()
                if kind == '"' and "/" in header:
                    top = header.split("/", 1)[0]
                    if (root / top).is_dir() and top in folders and not allowed(folders, folder, top):
                        problems.append(f"{rel}:{number}: {folder}/ may not include {header}")
                for prefix, users in system.items():
                    if kind == "<" and ("<" + header).startswith(prefix) and folder not in users:
                        problems.append(f"{rel}:{number}: {folder}/ may not include <{header}>")
        cmake = base / "CMakeLists.txt"
        if cmake.is_file():
            text = cmake.read_text()
            for m in LINK.finditer(text):
                number = text.count("\n", 0, m.start()) + 1
                for word in m.group(2).split():
                    if not PROJECT_TARGET.match(word) or word == "stepmap_options":
                        continue
                    other = target_folder(root, word)
                    if other and not allowed(folders, folder, other):
                        problems.append(f"{cmake.relative_to(root)}:{number}: {folder}/ may not "
                                        f"link {word} ({other}/)")
    problems += check_triples(root)
    return problems


def check_triples(root):
    problems = []
    for shader in sorted((root / "shaders").glob("*.comp")):
        name = shader.stem
        for part in (f"kernels/{name}.h", f"kernels/{name}.cpp", f"reference/{name}.h",
                     f"reference/{name}.cpp"):
            if not (root / part).is_file():
                problems.append(f"shaders/{shader.name}:1: no {part} (every shader is a triple)")
    return problems


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
    problems = check(root.resolve())
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        print(f"check_layers: {len(problems)} violations of scripts/layers.txt", file=sys.stderr)
        return 1
    print("check_layers: every include and link follows scripts/layers.txt; every shader is a triple")
    return 0


if __name__ == "__main__":
    sys.exit(main())
