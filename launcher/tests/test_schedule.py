"""The kill and restart schedule: parsing, validation, order, due times, and what is done when
(with a fake clock)."""
import unittest

from mader_launch import schedule
from mader_launch.schedule import Event, ScheduleError


class FakeClock:
    """Wall time that moves only when waited on; the run ends at `end` (None: never)."""

    def __init__(self, now, end=None):
        self.now, self.end, self.log = now, end, []

    def wait_until(self, t):
        if self.end is not None and t >= self.end:
            self.now = self.end
            return False
        self.now = max(self.now, t)
        return True

    def do(self, event):
        self.log.append((round(self.now, 6), event.what, event.id))


class BuildTest(unittest.TestCase):
    def test_time_order_then_the_text_as_sort_g_had_it(self):
        events = schedule.build(
            ["1@4", "2@1", "3@1.0", "10@1"], ["1@6", "2@3.5"], {"1", "2", "3", "10"}
        )
        self.assertEqual(
            events,
            [
                Event("1", "kill", "10"),
                Event("1", "kill", "2"),
                Event("1.0", "kill", "3"),
                Event("3.5", "restart", "2"),
                Event("4", "kill", "1"),
                Event("6", "restart", "1"),
            ],
        )

    def test_a_kill_before_a_restart_at_the_same_time(self):
        events = schedule.build(["1@2"], ["1@2"], {"1"})
        self.assertEqual([e.what for e in events], ["kill", "restart"])

    def test_ids_must_be_agents_of_the_scenario(self):
        with self.assertRaisesRegex(ScheduleError, "'7@1': no agent 7 in the scenario"):
            schedule.build(["7@1"], [], {"0", "1"})
        with self.assertRaisesRegex(ScheduleError, "no agent 5"):
            schedule.build([], ["5@1"], {"0"})

    def test_the_format(self):
        for bad in ("1", "1@", "@2", "a@1", "1@x", "1@-2", "-1@2", "1@2@3", "1@.5", " 1@2"):
            with self.subTest(bad=bad), self.assertRaisesRegex(ScheduleError, "expected ID@T"):
                schedule.check_format(bad)
        for good in ("0@0", "12@3.25", "1@10"):
            schedule.check_format(good)

    def test_due_is_epoch_plus_t_over_rate(self):
        self.assertAlmostEqual(schedule.due("1000.5", "2", "1"), 1002.5)
        self.assertAlmostEqual(schedule.due("1000.5", "2", "0.25"), 1008.5)
        self.assertAlmostEqual(schedule.due("1000", "1.5", "2"), 1000.75)


class RunTest(unittest.TestCase):
    def test_each_event_at_its_wall_time(self):
        clock = FakeClock(now=100.0)
        events = schedule.build(["1@2"], ["1@4"], {"0", "1"})
        done = schedule.run(events, "101.0", "0.5", clock.wait_until, clock.do)
        self.assertEqual(done, events)
        self.assertEqual(clock.log, [(105.0, "kill", "1"), (109.0, "restart", "1")])

    def test_events_after_the_end_of_the_run_are_dropped(self):
        clock = FakeClock(now=0.0, end=10.0)
        events = schedule.build(["1@2", "2@20"], ["1@30"], {"1", "2"})
        done = schedule.run(events, "1.0", "1", clock.wait_until, clock.do)
        self.assertEqual(clock.log, [(3.0, "kill", "1")])
        self.assertEqual(done, events[:1])

    def test_a_late_start_does_everything_due_at_once(self):
        clock = FakeClock(now=50.0)
        events = schedule.build(["0@1", "1@2"], [], {"0", "1"})
        schedule.run(events, "0", "1", clock.wait_until, clock.do)
        self.assertEqual(clock.log, [(50.0, "kill", "0"), (50.0, "kill", "1")])

    def test_nothing_to_do(self):
        clock = FakeClock(now=0.0)
        self.assertEqual(schedule.run([], "0", "1", clock.wait_until, clock.do), [])
        self.assertEqual(clock.log, [])


if __name__ == "__main__":
    unittest.main()
