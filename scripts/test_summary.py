#!/usr/bin/env python3
"""Summarises the JUnit XML results that catkin's run_tests leaves in build/test_results.

Prints one line per failed test case with the first line of its message and, indented below it,
the message's last lines (up to 20: where a failure says why, a test's own output ends), then
`N passed, N failed` (and `, N skipped` when some were skipped) as the last line. Exits 1 when anything failed or when no
test ran at all.
"""
import glob
import os
import sys
import xml.etree.ElementTree as ET

TAIL_LINES = 20


def cases(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        yield ("%s (unreadable result file)" % os.path.basename(path), "failed", [str(e)])
        return
    suites = [root] if root.tag == "testsuite" else root.iter("testsuite")
    for suite in suites:
        for case in suite.iter("testcase"):
            name = "%s.%s" % (case.get("classname", suite.get("name", "?")), case.get("name", "?"))
            bad = case.find("failure")
            if bad is None:
                bad = case.find("error")
            if bad is not None:
                lines = [l.rstrip() for l in (bad.get("message") or bad.text or "").strip().splitlines()]
                lines = [l for l in lines if l.strip()]
                yield (name, "failed", ([lines[0][:300]] if lines else [""]) + [l[:300] for l in lines[1:][-TAIL_LINES:]])
            elif case.find("skipped") is not None:
                yield (name, "skipped", "")
            else:
                yield (name, "passed", "")


def main():
    results_dir = sys.argv[1] if len(sys.argv) > 1 else "catkin_ws/build/test_results"
    counts = {"passed": 0, "failed": 0, "skipped": 0}
    files = sorted(glob.glob(os.path.join(results_dir, "**", "*.xml"), recursive=True))
    for path in files:
        for name, status, message in cases(path):
            counts[status] += 1
            if status == "failed":
                print("FAILED %s: %s  [%s]" % (name, message[0], os.path.relpath(path, results_dir)))
                for line in message[1:]:
                    print("    | " + line)
    if not files:
        print("no test results in %s" % results_dir)
    line = "%d passed, %d failed" % (counts["passed"], counts["failed"])
    if counts["skipped"]:
        line += ", %d skipped" % counts["skipped"]
    print(line)
    return 1 if counts["failed"] or counts["passed"] == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
