#!/usr/bin/env python3
"""How far a MuJoCo trace's final object position is reproducible, in MuJoCo and here.

    bench/trace_sensitivity.py FETCH_MJ TRACE [--copies N] [--seed S] [--steps-before K]

FETCH_MJ: an executable that steps the Gymnasium-Robotics Fetch scenes in MuJoCo 2.2.2 (the
`fetch_mj` harness, a small C++ tool kept outside this repository, docs/physics.md; it reads the
scene XMLs from the folder its FETCH_ASSETS variable names): `FETCH_MJ trace ENV ACTIONS --obj X Y
--goal X Y Z` must replay the action file from the env's setup with that object xy and goal and
print one row per step whose 5th and 6th columns are the object's x and y ('#' lines aside).
TRACE: a trace of tests/data/mujoco_traces (its .actions file beside it), e.g. slide_demo_b.

Makes N copies of the trace's action file, each with one component (x, y or z) of one of its first
K actions moved by +-1e-6 (the last digit the files carry: 50 nm of the pusher's target), replays
each in MuJoCo (`fetch_mj trace`) and here (`nsr rollout --actions`) from the same start, and
prints for both simulators the mean final object position, how far the copies end from it, and how
far apart the two means and the two unperturbed replays are. Where MuJoCo's own copies scatter by
more than a bound, the unperturbed replay's distance says nothing at that bound; the means'
distance does.
"""
import argparse
import csv
import math
import os
import random
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NSR = os.path.join(ROOT, "build", "experiments", "nsr")
TRACES = os.path.join(ROOT, "tests", "data", "mujoco_traces")
TASKS = {"reach": "FetchReach", "push": "FetchPush", "pick": "FetchPickAndPlace", "slide": "FetchSlide"}


def fail(message):
    print(f"trace_sensitivity.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_header(trace_path):
    """The trace's task name (the harness's, e.g. push), object xy and goal, from its '#' lines."""
    header = {}
    with open(trace_path) as trace:
        for line in trace:
            if not line.startswith("#"):
                continue
            words = line[1:].split()
            if words:
                header[words[0]] = words[1:]
            if "env=" in line:
                header["env"] = line.split("env=")[1].split()[0]
    if "env" not in header or "object_xy" not in header or "goal" not in header:
        fail(f"{trace_path}: no env=, object_xy or goal line in the header (an object task's trace?)")
    return header


def read_actions(actions_path):
    """The comment lines and the actions (lists of 4 strings) of an action file."""
    comments, actions = [], []
    with open(actions_path) as actions_file:
        for number, line in enumerate(actions_file, 1):
            if line.startswith("#") or not line.strip():
                comments.append(line)
                continue
            words = line.split()
            if len(words) != 4:
                fail(f"{actions_path}:{number}: expected 4 numbers, got {len(words)}")
            actions.append(words)
    return comments, actions


def mujoco_final(fetch_mj, header, actions_path):
    """MuJoCo's final object xy for an action file."""
    command = [fetch_mj, "trace", header["env"], actions_path, "--obj", *header["object_xy"],
               "--goal", *header["goal"]]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        fail(f"{' '.join(command)} failed: {result.stderr.strip()}")
    rows = [line.split() for line in result.stdout.splitlines() if line and not line.startswith("#")]
    return float(rows[-1][4]), float(rows[-1][5])


def our_final(header, actions_path, csv_path):
    """This project's final object xy for an action file."""
    command = [NSR, "rollout", "--env", TASKS[header["env"]], "--actions", actions_path,
               "--object-xy", ",".join(header["object_xy"]), "--goal", ",".join(header["goal"]),
               "--out", csv_path]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        fail(f"{' '.join(command)} failed: {result.stderr.strip()}")
    with open(csv_path) as states:
        last = list(csv.DictReader(states))[-1]
    return float(last["obj_x"]), float(last["obj_y"])


def summary(name, finals):
    """Prints and returns the mean of the final positions and their spread around it."""
    mean = (statistics.fmean(p[0] for p in finals), statistics.fmean(p[1] for p in finals))
    spread = [1000 * math.dist(p, mean) for p in finals]
    print(f"{name:7s} mean final object ({mean[0]:.4f}, {mean[1]:.4f}); copies end "
          f"{statistics.median(spread):.1f} mm from it (median), {max(spread):.1f} mm at most")
    return mean


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("fetch_mj", help="an executable fetch_mj")
    parser.add_argument("trace", help="a trace name in tests/data/mujoco_traces, e.g. slide_demo_b")
    parser.add_argument("--copies", type=int, default=40, help="perturbed copies (default 40)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the perturbations (default 1)")
    parser.add_argument("--steps-before", type=int, default=18,
                        help="perturb one of the first K actions (default 18: Slide's approach)")
    args = parser.parse_args()
    if not (os.path.isfile(args.fetch_mj) and os.access(args.fetch_mj, os.X_OK)):
        fail(f"{args.fetch_mj}: not an executable fetch_mj")
    if not os.access(NSR, os.X_OK):
        fail(f"{NSR} is not built (cmake --build build)")
    if args.copies < 1 or args.steps_before < 1:
        fail("--copies and --steps-before must be at least 1")
    trace_path = os.path.join(TRACES, args.trace + ".trace")
    actions_path = os.path.join(TRACES, args.trace + ".actions")
    for path in (trace_path, actions_path):
        if not os.path.isfile(path):
            fail(f"{path}: no such file")
    header = read_header(trace_path)
    comments, actions = read_actions(actions_path)
    if args.steps_before > len(actions):
        fail(f"--steps-before {args.steps_before}: the trace has {len(actions)} actions")

    rng = random.Random(args.seed)
    mujoco, ours = [], []
    with tempfile.TemporaryDirectory() as scratch:
        copy_path = os.path.join(scratch, "copy.actions")
        csv_path = os.path.join(scratch, "states.csv")
        for copy in range(args.copies + 1):
            changed = [list(a) for a in actions]
            if copy > 0:  # copy 0 is the unperturbed trace
                step, axis = rng.randrange(args.steps_before), rng.randrange(3)
                changed[step][axis] = f"{float(changed[step][axis]) + rng.choice((-1, 1)) * 1e-6:.6f}"
            with open(copy_path, "w") as out:
                out.writelines(comments)
                out.writelines(" ".join(a) + "\n" for a in changed)
            mujoco.append(mujoco_final(args.fetch_mj, header, copy_path))
            ours.append(our_final(header, copy_path, csv_path))

    print(f"{args.trace}: {args.copies} copies, one of the first {args.steps_before} actions moved "
          f"by 1e-6 in one of x, y, z (seed {args.seed})")
    mujoco_mean = summary("MuJoCo", mujoco)
    our_mean = summary("here", ours)
    print(f"means {1000 * math.dist(mujoco_mean, our_mean):.1f} mm apart; unperturbed replays "
          f"{1000 * math.dist(mujoco[0], ours[0]):.1f} mm apart")


if __name__ == "__main__":
    main()
