#!/usr/bin/env python3
"""Checks the project's layering: every `#include "stepmap/folder/..."` and every CMake link of
a project library against the table in scripts/layers.txt, that no project header is included
without its `stepmap/` root (docs/API.md, Headers), that the public headers of
scripts/public_headers.txt include no private one, and that every compute shader is a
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
                    top, rest = header.split("/", 1)
                    if top in folders and (root / top).is_dir():
                        problems.append(f"{rel}:{number}: write {header} as stepmap/{header}")
                    elif top == "stepmap" and "/" in rest:
                        top = rest.split("/", 1)[0]
                        if top in folders and not allowed(folders, folder, top):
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
    problems += check_public_headers(root)
    return problems


def public_headers(root):
    """The headers scripts/public_headers.txt names (paths or globs from the root)."""
    table = root / "scripts" / "public_headers.txt"
    headers, problems = set(), []
    for number, raw in enumerate(table.read_text().splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        found = sorted(p for p in root.glob(line) if p.is_file())
        if not found:
            problems.append(f"scripts/public_headers.txt:{number}: {line} matches no header")
        headers.update(p.relative_to(root).as_posix() for p in found)
    return headers, problems


def check_public_headers(root):
    """A public header includes only public headers of the project, and no Vulkan header."""
    headers, problems = public_headers(root)
    for header in sorted(headers):
        for number, line in enumerate((root / header).read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            kind, name = m.groups()
            if kind == "<" and name.startswith("vulkan/"):
                problems.append(f"{header}:{number}: a public header may not include <{name}>")
            elif kind == '"' and name.startswith("stepmap/") and name != "stepmap/version.h":
                if name[len("stepmap/"):] not in headers:
                    problems.append(f"{header}:{number}: public, but includes {name}, which is "
                                    "not in scripts/public_headers.txt")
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
    print("check_layers: every include and link follows scripts/layers.txt; every shader is a "
          "triple; the public headers include only public ones")
    return 0


if __name__ == "__main__":
    sys.exit(main())
