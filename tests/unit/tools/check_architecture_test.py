#!/usr/bin/env python3
"""tools/check_architecture on fake trees: a clean tree passes; each kind of violation makes it
exit 1 and name the file, the line and the rule.

  check_architecture_test.py PATH/TO/tools/check_architecture
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

SCRIPT = None
CLANG_FORMAT = ("BasedOnStyle: Google\nColumnLimit: 100\nDerivePointerAlignment: false\n"
                "PointerAlignment: Left\n")
# A clean tree: every module includes only its own or lower ones, all formatted.
CLEAN = {
    "formats/ply.h": "#pragma once\nint Ply();\n",
    "formats/ply.cpp": '#include "formats/ply.h"\n\nint Ply() { return 1; }\n',
    "stages/common/geometry.h": '#pragma once\n#include "formats/ply.h"\n',
    "stages/fine/fine.h": '#pragma once\n#include "stages/common/geometry.h"\n',
    "stages/fine/fine_stage.cpp": '#include "stages/fine/fine.h"\n' + "// Run.\n" * 140,
    "stages/metrics/metrics.h": '#pragma once\n#include "formats/ply.h"\n',
    "reports/report.h": '#pragma once\n#include "stages/fine/fine.h"\n',
    "sim/scene.h": '#pragma once\n#include "reports/report.h"\n',
    "pipeline/main.cpp": '#include "sim/scene.h"\n\nint main() { return 0; }\n',
    "tests/unit/a_test.cpp": '#include "pipeline/x.h"\n#include "stages/fine/fine.h"\n',
    "bench/b.cpp": '#include "tests/support/test_support.h"\n',
}


class CheckArchitectureTest(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="hm_check_architecture_")
        self.write(".clang-format", CLANG_FORMAT)
        for rel, text in CLEAN.items():
            self.write(rel, text)

    def tearDown(self):
        shutil.rmtree(self.root)

    def write(self, rel, text):
        path = os.path.join(self.root, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)

    def run_check(self, *extra):
        run = subprocess.run([sys.executable, SCRIPT, "--root", self.root] + list(extra),
                             capture_output=True, text=True)
        return run.returncode, run.stdout + run.stderr

    def expect_violation(self, *needles):
        code, out = self.run_check()
        self.assertEqual(code, 1, out)
        for needle in needles:
            self.assertIn(needle, out)

    def test_clean_tree_passes(self):
        code, out = self.run_check()
        self.assertEqual(code, 0, out)
        self.assertIn("no violations", out)

    def test_stage_includes_another_stage(self):
        self.write("stages/metrics/metrics.cpp", '#include "stages/fine/fine.h"\n')
        self.expect_violation('stages/metrics/metrics.cpp:1: includes "stages/fine/fine.h"',
                              "no other stage's")

    def test_formats_includes_ours(self):
        self.write("formats/las.cpp",
                   '#include "formats/ply.h"\n#include "stages/common/geometry.h"\n')
        self.expect_violation('formats/las.cpp:2: includes "stages/common/geometry.h"',
                              "formats/ includes nothing of ours")

    def test_upward_includes(self):
        self.write("stages/common/kdtree.h", '#pragma once\n#include "stages/fine/fine.h"\n')
        self.write("reports/sections.cpp", '#include "sim/scene.h"\n')
        self.write("stages/plan/plan.cpp", '#include "pipeline/commands.h"\n')
        code, out = self.run_check("--no-format")
        self.assertEqual(code, 1, out)
        self.assertIn('stages/common/kdtree.h:2: includes "stages/fine/fine.h"', out)
        self.assertIn('reports/sections.cpp:1: includes "sim/scene.h"', out)
        self.assertIn('stages/plan/plan.cpp:1: includes "pipeline/commands.h"', out)
        self.assertIn("3 violations", out)

    def test_library_includes_tests(self):
        self.write("sim/rig.cpp", '#include "tests/support/test_support.h"\n')
        self.expect_violation('sim/rig.cpp:1: includes "tests/support/test_support.h"')

    def test_long_adapter(self):
        self.write("stages/fine/fine_stage.cpp", "// Run.\n" * 151)
        self.expect_violation("stages/fine/fine_stage.cpp: 151 lines", "at most 150")

    def test_long_file(self):
        self.write("tests/unit/big_test.cpp", "// x\n" * 401)
        self.expect_violation("tests/unit/big_test.cpp: 401 lines", "at most 400")

    def test_format_drift(self):
        self.write("sim/rig.cpp", "int  Rig( ) {return 2;}\n")
        self.expect_violation("sim/rig.cpp: not clang-formatted at line 1")
        code, out = self.run_check("--no-format")
        self.assertEqual(code, 0, out)

    def test_missing_clang_format_fails(self):
        code, out = self.run_check("--clang-format", "no-such-clang-format-binary")
        self.assertEqual(code, 1, out)
        self.assertIn("not found", out)

    def test_missing_root_is_usage_error(self):
        code, out = self.run_check("--root", os.path.join(self.root, "absent"))
        self.assertEqual(code, 2, out)


if __name__ == "__main__":
    SCRIPT = os.path.abspath(sys.argv.pop(1))
    unittest.main(verbosity=2)
