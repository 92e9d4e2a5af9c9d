"""The layer check finds what it is for: an upward link, a cycle, an upward include, a
library outside the table. Run by ctest (Architecture.CheckFindsViolations)."""
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import check_layers  # noqa: E402

TABLE = """
| layer | target | folder | public headers | may use |
|---|---|---|---|---|
| core | `edgestamp_core` | `core` | | |
| sim | `edgestamp_sim` | `sim` | | core |
| dds | `edgestamp_dds` | `dds` | | sim |
"""


def targets(*lines):
    return check_layers.read_targets("\n".join(lines))


class CheckLayers(unittest.TestCase):
    def setUp(self):
        self.layers = check_layers.read_table(TABLE)
        self.dir = tempfile.TemporaryDirectory()
        for folder in ("core", "sim", "dds"):
            (Path(self.dir.name) / folder).mkdir()

    def tearDown(self):
        self.dir.cleanup()

    def findings(self, graph):
        return check_layers.check(self.layers, graph, self.dir.name)

    def test_a_clean_graph_has_no_findings(self):
        graph = targets("edgestamp_core|STATIC_LIBRARY|core|",
                        "edgestamp_sim|STATIC_LIBRARY|sim|edgestamp::core",
                        "edgestamp_dds|STATIC_LIBRARY|dds|$<BUILD_INTERFACE:edgestamp_sim>;yaml-cpp")
        self.assertEqual(self.findings(graph), [])

    def test_a_layer_linking_one_above_it_is_found(self):
        graph = targets("edgestamp_core|STATIC_LIBRARY|core|edgestamp_dds",
                        "edgestamp_sim|STATIC_LIBRARY|sim|edgestamp_core",
                        "edgestamp_dds|STATIC_LIBRARY|dds|")
        found = self.findings(graph)
        self.assertTrue(any("edgestamp_core (core) links edgestamp_dds" in f for f in found), found)

    def test_a_cycle_is_found(self):
        graph = targets("edgestamp_core|STATIC_LIBRARY|core|edgestamp_sim",
                        "edgestamp_sim|STATIC_LIBRARY|sim|edgestamp_core",
                        "edgestamp_dds|STATIC_LIBRARY|dds|edgestamp_sim")
        self.assertTrue(any("cycle" in f for f in self.findings(graph)))

    def test_an_include_from_a_layer_above_is_found(self):
        (Path(self.dir.name) / "sim" / "card.cpp").write_text('#include "edgestamp/dds/host.hpp"\n')
        graph = targets("edgestamp_core|STATIC_LIBRARY|core|",
                        "edgestamp_sim|STATIC_LIBRARY|sim|edgestamp_core",
                        "edgestamp_dds|STATIC_LIBRARY|dds|edgestamp_sim")
        found = self.findings(graph)
        self.assertTrue(any("sim/card.cpp: includes edgestamp/dds/host.hpp" in f for f in found),
                        found)

    def test_a_missing_target_and_an_unplaced_library_are_found(self):
        graph = targets("edgestamp_core|STATIC_LIBRARY|core|",
                        "edgestamp_sim|STATIC_LIBRARY|sim|edgestamp_core",
                        "edgestamp_extra|STATIC_LIBRARY|x|edgestamp_core")
        found = self.findings(graph)
        self.assertTrue(any("'edgestamp_dds' does not exist" in f for f in found), found)
        self.assertTrue(any(f.startswith("edgestamp_extra: a library") for f in found), found)


if __name__ == "__main__":
    unittest.main()
