"""The Python package's speed against the C++ env's on this machine, side by side.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_step_bench.py [--tasks T ...]
        [--seconds 2] [--repeats 3] [--pause-training]

For each task (default FetchReach FetchPush FetchPickAndPlace FetchSlide), the same protocol
on both sides: one env, uniform random actions in [-1, 1]^4, a reset every 50 steps (reset time
included), env steps per wall-clock second:
  1. C++: build/bench/task_step_bench's BM_TaskStep/<Task> (sim::FetchEnv, exact arm model);
  2. Python: nsr_bullet.FetchEnv(task), actions pre-generated as float64 arrays of shape (4,).
Then FetchPush with 2 envs on 1 and 2 threads: task_step_bench's BM_VectorPush2Envs against
nsr_bullet.VectorEnv (its next-step autoreset stands for the reset every 50 steps; both envs'
steps counted). Prints the best of --repeats runs of each (C++ and Python runs interleaved), the
Python/C++ ratios (the project's target: >= 0.85, Python at most 15 % slower), the 2-thread
vector env against the single Python env (target: >= 1.8x), the lockstep bound on that
speed-up (BM_LockstepBoundPush2Envs: each vector step lasts as long as its slower env step),
what two cores give two independent C++ processes (the machine's own scaling, which a shared
VM does not always make 2x), and the CPU model.

--seconds sets the Python measurements' length; the C++ benchmarks declare MinTime(3.0), which
google benchmark (1.7) prefers to --benchmark_min_time, so theirs take at least 3 s each.
Run it on a quiet machine: --pause-training stops a running `nsr train` (SIGSTOP) during the
measurement and resumes it (SIGCONT) afterwards, on errors and Ctrl-C too.
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CPP_BENCH = os.path.join(ROOT, "build", "bench", "task_step_bench")
DEFAULT_TASKS = ("FetchReach", "FetchPush", "FetchPickAndPlace", "FetchSlide")
EPISODE_STEPS = 50
ACTION_POOL = 1000  # pre-generated actions, cycled (20 episodes' worth)


def fail(message):
    """Prints a one-line error and exits with status 2."""
    print(f"python_step_bench.py: {message}", file=sys.stderr)
    sys.exit(2)


def cpu_model():
    """The CPU's "model name" from /proc/cpuinfo, and the CPU count."""
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            names = [line.split(":", 1)[1].strip() for line in cpuinfo
                     if line.startswith("model name")]
    except OSError:
        names = []
    return f"{names[0] if names else 'unknown'} ({os.cpu_count()} CPUs)"


def cpp_steps_per_s(benchmark, seconds):
    """env_steps_per_s of one run of a task_step_bench benchmark (named up to the '/' after
    which google benchmark appends min_time:.../real_time)."""
    return cpp_counter(benchmark, "env_steps_per_s", seconds)


def cpp_counter(benchmark, counter, seconds, processes=1):
    """The counter `counter` of the task_step_bench benchmark `benchmark`, summed over
    `processes` runs of it at once."""
    command = [CPP_BENCH, f"--benchmark_filter=^{benchmark}/", "--benchmark_format=json",
               f"--benchmark_min_time={seconds}"]
    runs = [subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for _ in range(processes)]
    total = 0.0
    for run in runs:
        stdout, stderr = run.communicate()
        if run.returncode != 0:
            fail(f"{' '.join(command)} failed: {stderr.strip()[-300:]}")
        total += json.loads(stdout)["benchmarks"][0][counter]
    return total


def cpp_two_processes_steps_per_s(seconds):
    """Env steps/s of two BM_TaskStep/FetchPush processes run at once, summed: what this
    machine's two cores give two independent envs right now (a shared VM's second core is not
    always a whole one)."""
    return cpp_counter("BM_TaskStep/FetchPush", "env_steps_per_s", seconds, processes=2)


def check_cpp_benchmarks(tasks, vector):
    """Exits with an error unless task_step_bench has the benchmarks this run needs."""
    listed = subprocess.run([CPP_BENCH, "--benchmark_list_tests"], capture_output=True,
                            text=True).stdout.split()
    needed = [f"BM_TaskStep/{task}/" for task in tasks]
    if vector:
        needed += ["BM_VectorPush2Envs/threads:1/", "BM_VectorPush2Envs/threads:2/",
                   "BM_LockstepBoundPush2Envs/"]
    missing = [name for name in needed if not any(test.startswith(name) for test in listed)]
    if missing:
        fail(f"task_step_bench has no benchmark {', '.join(n[:-1] for n in missing)} "
             f"(see {CPP_BENCH} --benchmark_list_tests)")


def best_of(repeats, *measurements):
    """The best result of each zero-argument function over `repeats` rounds, the functions
    interleaved in each round (so that a passing disturbance costs one sample, not one side)."""
    results = [[] for _ in measurements]
    for _ in range(repeats):
        for result, measurement in zip(results, measurements):
            result.append(measurement())
    return [max(result) for result in results]


def random_actions(shape, seed):
    """ACTION_POOL uniform random actions in [-1, 1], each a float64 array of shape `shape`."""
    return list(np.random.default_rng(seed).uniform(-1.0, 1.0, (ACTION_POOL, *shape)))


def python_single_steps_per_s(nsr_bullet, task, seconds, seed):
    """Env steps/s of nsr_bullet.FetchEnv(task): episodes of 50 steps, each after the first
    preceded by a reset, until `seconds` have passed (after one warm-up episode)."""
    env = nsr_bullet.FetchEnv(task)
    actions = random_actions((4,), seed)
    env.reset(seed=seed)
    for action in actions[:EPISODE_STEPS]:  # warm-up
        env.step(action)
    steps, start = 0, time.perf_counter()
    while True:
        env.reset()
        for _ in range(EPISODE_STEPS):
            env.step(actions[steps % ACTION_POOL])
            steps += 1
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


def python_vector_steps_per_s(nsr_bullet, num_threads, seconds, seed, num_envs=2):
    """Env steps/s, all envs counted, of nsr_bullet.VectorEnv("FetchPush", num_envs,
    num_threads): step calls only, after one reset; every 51st call is the autoreset that
    follows an episode's 50th step (timed, as the C++ side's reset, but not counted)."""
    vector = nsr_bullet.VectorEnv("FetchPush", num_envs=num_envs, num_threads=num_threads)
    actions = random_actions((num_envs, 4), seed)
    vector.reset(seed=seed)
    for action in actions[:EPISODE_STEPS]:  # warm-up episode; its autoreset opens the loop
        vector.step(action)
    steps, calls, start = 0, 0, time.perf_counter()
    while True:
        for _ in range(EPISODE_STEPS + 1):  # the autoreset, then 50 steps
            vector.step(actions[calls % ACTION_POOL])
            calls += 1
        steps += EPISODE_STEPS * num_envs
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


def training_pids():
    """The pids of running `nsr train` processes (pgrep -f "exe train"), this one excluded."""
    result = subprocess.run(["pgrep", "-f", "exe train"], capture_output=True, text=True)
    return [int(pid) for pid in result.stdout.split() if int(pid) != os.getpid()]


def signal_all(pids, signum):
    """Sends `signum` to each pid, skipping those that have ended."""
    for pid in pids:
        try:
            os.kill(pid, signum)
        except ProcessLookupError:
            pass


def measure(args, nsr_bullet):
    """Runs every measurement, printing the table as it goes."""
    seconds, repeats = args.seconds, args.repeats
    seeds = iter(range(1, 1000))  # a new reset seed and action stream for each Python run

    def single(task):
        return lambda: python_single_steps_per_s(nsr_bullet, task, seconds, next(seeds))

    print(f"{'task':<20}{'C++ steps/s':>13}{'Python steps/s':>16}{'Python/C++':>12}  (>= 0.85)")
    python_single = {}
    for task in args.tasks:
        cpp, python_single[task] = best_of(
            repeats, lambda: cpp_steps_per_s(f"BM_TaskStep/{task}", seconds), single(task))
        ratio = python_single[task] / cpp
        verdict = "ok" if ratio >= 0.85 else "SLOWER by more than 15 %"
        print(f"{task:<20}{cpp:>13.0f}{python_single[task]:>16.0f}{ratio:>12.3f}  {verdict}",
              flush=True)
    if args.no_vector:
        return
    if "FetchPush" not in python_single:  # the vector env's reference
        python_single["FetchPush"], = best_of(repeats, single("FetchPush"))
    reference = python_single["FetchPush"]
    print(f"\n{'FetchPush, 2 envs':<20}{'C++ steps/s':>13}{'Python steps/s':>16}"
          f"{'Python/C++':>12}{'x single Python':>17}")
    two_cores = None
    for threads in (1, 2):
        measurements = [
            lambda: cpp_steps_per_s(f"BM_VectorPush2Envs/threads:{threads}", seconds),
            lambda: python_vector_steps_per_s(nsr_bullet, threads, seconds, next(seeds))]
        if threads == 2:  # the machine's own 2-core scaling, interleaved with the vector runs
            measurements += [lambda: cpp_steps_per_s("BM_TaskStep/FetchPush", seconds),
                             lambda: cpp_two_processes_steps_per_s(seconds)]
        results = best_of(repeats, *measurements)
        cpp, python = results[:2]
        if threads == 2:
            two_cores = results[3] / results[2]
        verdict = ("ok" if python / reference >= 1.8 else "below 1.8x") if threads == 2 else ""
        label = f"{threads} thread{'s' if threads > 1 else ''}"
        print(f"{label:<20}{cpp:>13.0f}{python:>16.0f}{python / cpp:>12.3f}"
              f"{python / reference:>16.2f}x  {verdict}", flush=True)
    print(f"(x single Python: against the single Python FetchPush env's {reference:.0f} "
          f"steps/s; acceptance for 2 threads: >= 1.8x)")
    bound, = best_of(repeats, lambda: cpp_counter("BM_LockstepBoundPush2Envs", "lockstep_bound",
                                                  seconds))
    print(f"lockstep bound: {bound:.3f}x (the most 2 threads can give 2 envs stepped together, "
          f"as each step waits for the slower env: task_step_bench's BM_LockstepBoundPush2Envs)")
    print(f"two cores: {two_cores:.2f}x (two C++ FetchPush processes at once against one alone, "
          f"measured between the 2-thread runs: below 2 where the VM's second core is shared)")


def main():
    """Parses the options, checks the builds, pauses training if asked, and measures."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", default=list(DEFAULT_TASKS))
    parser.add_argument("--seconds", type=float, default=2.0,
                        help="time per measurement (default 2; C++ at least 3, see above)")
    parser.add_argument("--repeats", type=int, default=3,
                        help="runs of each, interleaved (best kept)")
    parser.add_argument("--no-vector", action="store_true", help="skip the vector env lines")
    parser.add_argument("--pause-training", action="store_true",
                        help="SIGSTOP running `nsr train` processes while measuring")
    args = parser.parse_args()
    if args.seconds <= 0 or args.repeats < 1:
        fail("--seconds must be positive and --repeats at least 1")
    try:
        import nsr_bullet
    except ImportError as error:
        fail(f"nsr_bullet is not importable ({error}): build it (cmake --build build --target "
             f"nsr_python_core) and run with PYTHONPATH=build/python /usr/bin/python3")
    if not os.access(CPP_BENCH, os.X_OK):
        fail(f"{CPP_BENCH} is not built (cmake --build build --target task_step_bench)")
    check_cpp_benchmarks(args.tasks, not args.no_vector)

    print(f"CPU: {cpu_model()}")
    print(f"command: {' '.join([sys.executable] + sys.argv)}")
    pids = training_pids()
    if pids and not args.pause_training:
        print(f"warning: training is running (pid {' '.join(map(str, pids))}); the numbers "
              f"are only meaningful on a quiet machine: --pause-training")
    if not args.pause_training:
        pids = []
    # SIGTERM and SIGHUP end the run through the `finally` below, as Ctrl-C does.
    for signum in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, lambda number, frame: sys.exit(128 + number))
    try:
        if pids:
            signal_all(pids, signal.SIGSTOP)
            print(f"paused training (pid {' '.join(map(str, pids))}) while measuring")
            time.sleep(1.0)  # let the machine settle
        print()
        measure(args, nsr_bullet)
    except KeyboardInterrupt:
        print("python_step_bench.py: interrupted", file=sys.stderr)
        sys.exit(130)
    finally:
        if pids:
            signal_all(pids, signal.SIGCONT)
            print(f"resumed training (pid {' '.join(map(str, pids))})")


if __name__ == "__main__":
    main()
