"""The fault spec from the simple flags, delta_DC's default, the epoch and the clock offsets."""
import unittest

from mader_launch import spec


class SpecTest(unittest.TestCase):
    def test_nothing(self):
        self.assertEqual(spec.fault_spec(), "")
        self.assertEqual(spec.fault_spec("0", "0.0", "0", "0", "0", ""), "")

    def test_the_simple_flags_in_order_then_fault(self):
        self.assertEqual(
            spec.fault_spec("100", "5", "0.1", "0.05", "0.02", "drop=agent:1"),
            "delay=100ms,jitter=uniform:5ms,loss=0.1,dup=0.05,reorder=0.02,drop=agent:1",
        )
        self.assertEqual(spec.fault_spec(loss="0.10"), "loss=0.10")
        self.assertEqual(spec.fault_spec(delay_ms="0", reorder="0.3"), "reorder=0.3")
        self.assertEqual(spec.fault_spec(fault="loss=0.2"), "loss=0.2")

    def test_delta_dc_is_delay_plus_75(self):
        self.assertEqual(spec.delta_dc_ms("0"), "75")
        self.assertEqual(spec.delta_dc_ms("100"), "175")
        self.assertEqual(spec.delta_dc_ms("12.5"), "87.5")

    def test_startup_and_epoch(self):
        self.assertAlmostEqual(spec.startup_s(4, False), 2.1)
        self.assertAlmostEqual(spec.startup_s(4, True), 2.1 + 1.4)
        self.assertEqual(spec.epoch(1000.0, 4, False), "1002.100000")
        self.assertEqual(spec.epoch(1000.25, 10, True), "1005.250000")
        # The start-up is rounded to the millisecond first, as it was printed with %.3f.
        self.assertEqual(spec.epoch(0.0, 1, False), "1.650000")
        self.assertEqual(spec.epoch(0.0, 3, False), "1.950000")

    def test_clock_offset_in_seconds(self):
        self.assertEqual(spec.clock_offset_s("-30"), "-0.030000")
        self.assertEqual(spec.clock_offset_s("12.5"), "0.012500")


if __name__ == "__main__":
    unittest.main()
