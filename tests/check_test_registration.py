#!/usr/bin/env python3
"""Checks that every test CTest knows in a build folder has a timeout and exactly one of the
labels fast and slow (tests/CMakeLists.txt, "Labels and timeouts"), so that no test runs
unbounded and `ctest -L fast` and `ctest -L slow` together run the whole suite.

    python3 tests/check_test_registration.py BUILD_DIR [CTEST]
"""
import json
import subprocess
import sys


def main() -> int:
    if len(sys.argv) not in (2, 3):
        print("usage: check_test_registration.py BUILD_DIR [CTEST]", file=sys.stderr)
        return 2
    build_dir = sys.argv[1]
    ctest = sys.argv[2] if len(sys.argv) == 3 else "ctest"
    listing = subprocess.run([ctest, "--test-dir", build_dir, "--show-only=json-v1"],
                             capture_output=True, text=True)
    if listing.returncode != 0:
        print(f"check_test_registration: {ctest} --show-only failed: {listing.stderr.strip()}",
              file=sys.stderr)
        return 1
    tests = json.loads(listing.stdout)["tests"]

    problems = []
    for test in tests:
        properties = {p["name"]: p["value"] for p in test.get("properties", [])}
        labels = properties.get("LABELS", [])
        speeds = [label for label in labels if label in ("fast", "slow")]
        if len(speeds) != 1:
            problems.append(f"{test['name']}: labels {labels} (needs exactly one of fast, slow)")
        if properties.get("TIMEOUT", 0) <= 0:
            problems.append(f"{test['name']}: no timeout")
    if not tests:
        problems.append(f"no tests registered in {build_dir}")
    if problems:
        print("check_test_registration: tests without a speed label or a timeout:",
              file=sys.stderr)
        for problem in problems:
            print("  " + problem, file=sys.stderr)
        return 1
    print(f"check_test_registration: all {len(tests)} tests have a fast or slow label and a "
          "timeout")
    return 0


if __name__ == "__main__":
    sys.exit(main())
