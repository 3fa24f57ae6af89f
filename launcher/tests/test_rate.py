"""The default rate rule against the outputs of the rule it replaced (rate_rule_table.txt, made
by the awk of the former launch-scripts/swap.sh for every case listed)."""
import os
import unittest

from mader_launch import rate

TABLE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "rate_rule_table.txt")


class RateRuleTest(unittest.TestCase):
    def test_the_former_rule_for_every_case_of_the_table(self):
        with open(TABLE, encoding="utf-8") as f:
            rows = [line.rstrip("\n").split("|") for line in f if not line.startswith("#")]
        self.assertGreater(len(rows), 400)
        for cores, agents, dynamic, want_rate, want_why in rows:
            with self.subTest(cores=cores, agents=agents, dynamic=dynamic):
                self.assertEqual(
                    rate.rate_rule(int(cores), int(agents), int(dynamic)), (want_rate, want_why)
                )

    def test_a_few_cases_by_hand(self):
        self.assertEqual(rate.rate_rule(2, 8, 0)[0], "1")
        self.assertEqual(rate.rate_rule(2, 9, 0)[0], "0.5")
        self.assertEqual(rate.rate_rule(2, 8, 12)[0], "0.5")
        self.assertEqual(
            rate.rate_rule(2, 12, 3),
            ("0.25", "12 agents among 3 dynamic obstacles on 2 cores: agents x rate <= 2 per core"),
        )
        r, why = rate.rate_rule(1, 1000, 0)
        self.assertEqual(r, "0.015625")
        self.assertTrue(why.endswith(" not reached at the lowest rate, 1/64"))

    def test_given_rates(self):
        for good in ("1", "0.5", "100", "0.015625", "3.0"):
            self.assertTrue(rate.valid_rate(good), good)
        for bad in ("0", "0.0", "-1", "abc", "101", "100.5", "1e2", ".5", "1.", ""):
            self.assertFalse(rate.valid_rate(bad), bad)


if __name__ == "__main__":
    unittest.main()
