"""check.py fails on what docs/layers.md forbids: each test builds a small tree with the real
table, adds one forbidden include, call or link, and expects exactly that violation."""
import os
import shutil
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import check  # noqa: E402


class LayeringCheck(unittest.TestCase):
    def setUp(self):
        self.tree = tempfile.mkdtemp(prefix="layering_")
        os.makedirs(os.path.join(self.tree, "docs"))
        shutil.copy(os.path.join(ROOT, "docs", "layers.md"), os.path.join(self.tree, "docs"))
        self.write("core/include/mader/types.hpp", "#pragma once\n#include <Eigen/Dense>\n")
        self.write("core/src/types.cpp", '#include "mader/types.hpp"\n')
        self.write("agent/include/mader/planner.hpp", '#include "mader/types.hpp"\n#include <chrono>\n'
                   "inline double now() { return std::chrono::steady_clock::now().time_since_epoch().count(); }\n")
        self.write("sim/include/mader_sim/clock.hpp", "#include <time.h>\n// CLOCK_REALTIME\n"
                   "inline void f() { timespec t; clock_gettime(CLOCK_REALTIME, &t); }\n")
        self.write("scenario/include/mader_scenario/scenario.hpp", '#include "mader_sim/models.hpp"\n')
        self.write("agent/node/agent_main.cpp", '#include <thread>\n#include "mader_dds/wire.hpp"\n')
        self.write("scenario/CMakeLists.txt",
                   "add_library(mader_scenario src/scenario.cpp)\n"
                   "target_link_libraries(mader_scenario PUBLIC mader_core mader_sim PRIVATE yaml-cpp)\n")

    def tearDown(self):
        shutil.rmtree(self.tree)

    def write(self, rel, text):
        path = os.path.join(self.tree, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)

    def violations(self):
        return check.check(self.tree)

    def assertOneViolation(self, *words):
        v = self.violations()
        self.assertEqual(len(v), 1, v)
        for w in words:
            self.assertIn(w, v[0])

    def test_the_clean_tree_passes(self):
        self.assertEqual(self.violations(), [])

    def test_the_source_tree_passes(self):
        self.assertEqual(check.check(ROOT), [])

    def test_thread_header_in_the_planner_fails(self):
        self.write("agent/src/octopus.cpp", "#include <thread>\n")
        self.assertOneViolation("agent/src/octopus.cpp:1", "<thread>")

    def test_mutex_in_core_fails(self):
        self.write("core/src/cache.cpp", "#include <vector>\n#include <mutex>\n")
        self.assertOneViolation("core/src/cache.cpp:2", "<mutex>")

    def test_dds_header_in_the_planner_fails(self):
        self.write("agent/src/deconfliction.cpp", '#include "mader_dds/wire.hpp"\n')
        self.assertOneViolation("agent/src/deconfliction.cpp:1", "room planner", "mader_dds/wire.hpp")

    def test_cyclone_in_sim_fails(self):
        self.write("sim/src/fault_shim.cpp", "#include <dds/dds.h>\n")
        self.assertOneViolation("sim/src/fault_shim.cpp:1", "DDS")

    def test_wall_clock_in_the_planner_fails(self):
        self.write("agent/src/planner.cpp", "auto t = std::chrono::system_clock::now();\n")
        self.assertOneViolation("agent/src/planner.cpp:1", "system_clock")

    def test_sleep_in_sim_fails_outside_the_clock(self):
        self.write("sim/src/fault_shim.cpp", "void f() { std::this_thread::sleep_for(d); }\n")
        self.assertOneViolation("sim/src/fault_shim.cpp:1", "sleep_for")

    def test_scenario_including_obstacles_fails(self):
        self.write("scenario/src/scenario.cpp", '#include "mader_obstacles/fit.hpp"\n')
        self.assertOneViolation("scenario/src/scenario.cpp:1", "room scenario", "room obstacles")

    def test_core_including_another_room_fails(self):
        self.write("core/src/piecewise.cpp", '#include "mader/planner.hpp"\n')
        self.assertOneViolation("core/src/piecewise.cpp:1", "room core", "room planner")

    def test_a_forbidden_link_fails(self):
        self.write("scenario/CMakeLists.txt",
                   "add_library(mader_scenario src/scenario.cpp)\n"
                   "target_link_libraries(mader_scenario PUBLIC mader_core # the core\n"
                   "                      mader_planner PRIVATE yaml-cpp)\n")
        self.assertOneViolation("scenario/CMakeLists.txt:2", "mader_planner", "room planner")

    def test_dds_link_outside_the_dds_room_fails(self):
        self.write("agent/CMakeLists.txt", "target_link_libraries(mader_agent_runtime PUBLIC CycloneDDS::ddsc)\n")
        self.assertOneViolation("agent/CMakeLists.txt:1", "CycloneDDS::ddsc")

    def test_processes_may_use_every_room(self):
        self.write("monitor/node/monitor_main.cpp", '#include <thread>\n#include "mader_dds/dds.hpp"\n')
        self.assertEqual(self.violations(), [])

    def test_the_main_entry_exits_1_on_a_violation(self):
        self.write("core/src/types.cpp", '#include "mader_sim/clock.hpp"\n')
        self.assertEqual(check.main(["check.py", self.tree]), 1)
        self.assertEqual(check.main(["check.py", ROOT]), 0)


if __name__ == "__main__":
    unittest.main()
