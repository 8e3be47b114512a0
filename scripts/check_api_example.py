#!/usr/bin/env python3
"""Checks that the example in docs/API.md is the compiled one: the C++ block after the line
`<!-- api-example -->` must equal the lines of examples/online_mapping/online_mapping.cpp between
its `// [api-example]` and `// [/api-example]` marks (the marks left out). Exits 1 on a difference,
printing both."""
import pathlib
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
source = (root / "examples/online_mapping/online_mapping.cpp").read_text().splitlines()
start = next(i for i, l in enumerate(source) if l.strip().startswith("// [api-example]"))
end = next(i for i, l in enumerate(source) if l.strip() == "// [/api-example]")
code = [l[2:] if l.startswith("  ") else l for l in source[start + 1:end]]

doc = (root / "docs/API.md").read_text().splitlines()
mark = doc.index("<!-- api-example -->")
if not doc[mark + 1].startswith("```"):
    sys.exit("docs/API.md: no code block after <!-- api-example -->")
close = next(i for i in range(mark + 2, len(doc)) if doc[i].startswith("```"))
shown = doc[mark + 2:close]
if shown != code:
    print("docs/API.md's example differs from examples/online_mapping/online_mapping.cpp:",
          file=sys.stderr)
    for a, b in zip(shown + [""] * len(code), code + [""] * len(shown)):
        if a != b:
            print(f"  doc:    {a}\n  source: {b}", file=sys.stderr)
            break
    sys.exit(1)
print(f"check_api_example: docs/API.md shows the compiled example ({len(code)} lines)")
