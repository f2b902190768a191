#!/usr/bin/env python3
"""rostest: the rviz review's rules (scripts/rviz_review.py). The displays of the shipped configs
are found with their topics and frames; against a graph where everything exists nothing is
reported; a display naming a topic nobody publishes or a frame that does not exist is reported
by its name. The review against the running cell (screenshots included) is `./cell review`;
here it also runs once with --check-only on the shipped configs and on a broken one."""
import copy
import glob
import os
import subprocess
import sys
import tempfile
import unittest

import rostest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
for candidate in (os.path.join(ROOT, "scripts"), os.path.join(ROOT, "..", "..", "..", "scripts")):
    if os.path.exists(os.path.join(candidate, "rviz_review.py")):
        SCRIPTS = os.path.realpath(candidate)
sys.path.insert(0, SCRIPTS)
import rviz_review  # noqa: E402

RVIZ_DIR = os.path.join(os.path.dirname(SCRIPTS), "rviz")


def broken(config):
    """The config with its first topic display pointed at a topic nobody publishes, and a grid in
    a frame that does not exist."""
    c = copy.deepcopy(config)
    for d in c["Visualization Manager"]["Displays"]:
        if "Topic" in d:
            d["Topic"] = "/nobody/publishes/this"
            break
    for d in c["Visualization Manager"]["Displays"]:
        if d.get("Class") == "rviz/Grid":
            d["Reference Frame"] = "nowhere_link"
    return c


class RvizReviewRules(unittest.TestCase):
    def configs(self):
        paths = sorted(glob.glob(os.path.join(RVIZ_DIR, "*.rviz")))
        self.assertTrue(paths, RVIZ_DIR)
        return paths

    def test_displays_topics_and_frames_are_found(self):
        fixed, found = rviz_review.displays(rviz_review.load_config(os.path.join(RVIZ_DIR, "cell.rviz")))
        self.assertEqual(fixed, "cell")
        names = [f[0] for f in found]
        topics = [t for f in found for t in f[2]]
        self.assertIn("Scan scanner_1", names)
        self.assertIn("/scanner_1/scan", topics)
        self.assertIn("/scanner_zones/markers", topics)
        self.assertIn("cell", [fr for f in found for fr in f[3]])

    def test_a_complete_graph_has_no_problems(self):
        for path in self.configs():
            fixed, found = rviz_review.displays(rviz_review.load_config(path))
            self.assertEqual(rviz_review.problems(fixed, found, lambda t: True, lambda f: True), [], path)

    def test_a_missing_topic_or_frame_names_the_display(self):
        config = broken(rviz_review.load_config(os.path.join(RVIZ_DIR, "cell.rviz")))
        fixed, found = rviz_review.displays(config)
        published = {t for f in rviz_review.displays(rviz_review.load_config(os.path.join(RVIZ_DIR, "cell.rviz")))[1] for t in f[2]}
        bad = rviz_review.problems(fixed, found, lambda t: t in published, lambda f: f != "nowhere_link")
        self.assertEqual(len(bad), 2, bad)
        self.assertTrue(any("topic /nobody/publishes/this is not published" in b and "display '" in b for b in bad), bad)
        self.assertTrue(any("display 'Floor grid'" in b and "frame 'nowhere_link'" in b for b in bad), bad)

    def test_the_review_runs_on_the_cell_and_fails_naming_the_display(self):
        with tempfile.TemporaryDirectory() as tmp:
            bad_path = os.path.join(tmp, "broken.rviz")
            with open(bad_path, "w") as f:
                yaml.safe_dump(broken(rviz_review.load_config(os.path.join(RVIZ_DIR, "cell.rviz"))), f)
            run = subprocess.run([sys.executable, os.path.join(SCRIPTS, "rviz_review.py"), "--check-only"] + self.configs()
                                 + [bad_path], capture_output=True, text=True, timeout=240)
        self.assertEqual(run.returncode, 1, run.stdout + run.stderr)
        failures = [l for l in run.stderr.splitlines() if "FAIL" in l]
        self.assertTrue(failures, run.stderr)
        self.assertTrue(all(l.startswith("rviz_review: FAIL broken:") for l in failures),
                        "only the broken config may fail:\n" + run.stderr)
        self.assertTrue(any("/nobody/publishes/this" in l for l in failures), run.stderr)
        self.assertTrue(any("display 'Floor grid'" in l for l in failures), run.stderr)


if __name__ == "__main__":
    rostest.rosrun("cell_description", "rviz_review_rules", RvizReviewRules)
