#!/usr/bin/env python3
"""The layer rule of docs/architecture.md, checked against the real build.

    check_layers.py ARCHITECTURE_MD TARGETS_TXT SOURCE_DIR

ARCHITECTURE_MD holds the table of layers (target, folder, "may use"); TARGETS_TXT is what
cmake/EdgestampTargetGraph.cmake wrote at configure time. Fails (exit 1, one line per
finding) when a table target does not exist, a library of the project is not in the table,
a target links a project target it may not use, the graph has a cycle, or a source of a
layer includes a public header of a layer it may not use.
"""
import re
import sys
from pathlib import Path

# Public header folders (edgestamp/<folder>/...) and the layer that owns each.
HEADER_LAYER = {"core": "core", "sim": "sim", "config": "config", "compare": "compare",
                "dds": "dds", "benchmarks": "benchmarks", "msg": "idl", "internal": "internal"}
INTERFACE_HEADERS = {"edgestamp/plugin_abi.h", "edgestamp/card_abi.h", "edgestamp/estimator.hpp"}


def read_table(markdown):
    """{layer: (target, folder, [may use])} from the table whose header starts '| layer |'."""
    layers, in_table = {}, False
    for line in markdown.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| layer |"):
            in_table = True
            continue
        if not in_table:
            continue
        if not line.startswith("|"):
            break
        if set(cells[0]) <= set("-: "):
            continue
        layer, target, folder, _, uses = cells[:5]
        uses = [u.strip() for u in uses.split(",") if u.strip()]
        layers[layer] = (target.strip("`"), folder.strip("`"), uses)
    return layers


def read_targets(text):
    """{target: (type, source dir, [direct links])}; generator expressions unwrapped."""
    targets = {}
    for line in text.splitlines():
        if not line.strip():
            continue
        name, kind, folder, links = line.split("|", 3)
        names = []
        for link in links.split(";"):
            link = re.sub(r"^\$<(?:BUILD_INTERFACE|LINK_ONLY):(.*)>$", r"\1", link.strip())
            if link:
                names.append(link.replace("edgestamp::", "edgestamp_"))
        targets[name] = (kind, folder, names)
    return targets


def closure(layers, layer):
    """Every layer `layer` may use, directly or through the ones it may use."""
    seen, todo = set(), list(layers[layer][2])
    while todo:
        lower = todo.pop()
        if lower in seen or lower not in layers:
            continue
        seen.add(lower)
        todo.extend(layers[lower][2])
    return seen


def find_cycle(graph):
    """A list of nodes forming a cycle, or None."""
    state, stack = {}, []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in graph.get(node, []):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if state.get(nxt) is None:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in graph:
        if state.get(node) is None:
            found = visit(node)
            if found:
                return found
    return None


def check(layers, targets, source_dir):
    findings = []
    by_target = {target: layer for layer, (target, _, _) in layers.items()}
    for layer, (_, _, uses) in layers.items():
        for lower in uses:
            if lower not in layers:
                findings.append(f"table: layer '{layer}' may use '{lower}', which is no layer")
    for target in by_target:
        if target not in targets:
            findings.append(f"table: target '{target}' does not exist in the build")
    for name, (kind, _, _) in targets.items():
        project_library = kind.endswith("_LIBRARY") and name.startswith("edgestamp_")
        if project_library and not name.startswith("edgestamp_test") and name not in by_target:
            findings.append(f"{name}: a library of the project that docs/architecture.md "
                            "does not place in a layer")

    graph = {name: [l for l in links if l in targets] for name, (_, _, links) in targets.items()}
    for name, links in graph.items():
        if name not in by_target:
            continue
        layer = by_target[name]
        allowed = closure(layers, layer)
        for link in links:
            if link in by_target and by_target[link] not in allowed:
                findings.append(f"{name} ({layer}) links {link} ({by_target[link]}), "
                                f"a layer it may not use (may use: {', '.join(sorted(allowed))})")
    cycle = find_cycle(graph)
    if cycle:
        findings.append("the target graph has a cycle: " + " -> ".join(cycle))

    include = re.compile(r'^\s*#\s*include\s*"(edgestamp/[^"]+)"', re.M)
    for layer, (_, folder, _) in layers.items():
        allowed = closure(layers, layer) | {layer}
        root = Path(source_dir) / folder
        if folder in ("", ".") or not root.is_dir():
            continue
        for path in sorted(root.rglob("*")):
            if path.suffix not in (".cpp", ".hpp", ".h", ".cxx"):
                continue
            for header in include.findall(path.read_text(errors="replace")):
                if header in INTERFACE_HEADERS:
                    owner = "interface"
                else:
                    owner = HEADER_LAYER.get(header.split("/")[1])
                if owner and owner not in allowed:
                    rel = path.relative_to(source_dir)
                    findings.append(f"{rel}: includes {header} of layer '{owner}', "
                                    f"which layer '{layer}' may not use")
    return findings


def main(argv):
    if len(argv) != 4:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    layers = read_table(Path(argv[1]).read_text())
    if not layers:
        print(f"{argv[1]}: no '| layer |' table", file=sys.stderr)
        return 1
    targets = read_targets(Path(argv[2]).read_text())
    findings = check(layers, targets, argv[3])
    for finding in findings:
        print(finding, file=sys.stderr)
    print(f"{len(layers)} layers, {len(targets)} targets: "
          f"{'OK' if not findings else f'{len(findings)} findings'}")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
