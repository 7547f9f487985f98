"""The cost of the paper's study (scripts/reproduce-paper --budget full) on this machine.

The study is 20 evolutions (configs/paper/{scalability,adaptation}/*.textproto), each of
up to 1 + 100 generations x 50 genomes x 8 trials, then 100 fresh placements of each best
genome. Its cost is counted in robot-ticks (robots x ticks of every trial simulated) and
projected from the speed of `forage-sim bench` on each setting, one thread per core.
The projection is an upper bound on the evolutions: the stopping rule (diversity and
mean/best fitness) usually ends them before the generation limit.
"""
import os
import re
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The full budget: forage.proto's GA defaults (population, generations after the
# initial one, trials) and the evaluation placements of reproduce-paper --budget full.
FULL_BUDGET = dict(population=50, generations=100, trials=8, placements=100)
TICKS_PER_SECOND = 16  # model.ticks_per_second's default; the paper configs keep it
RATE = re.compile(r"robot-ticks per second: ([0-9.e+]+)")


def paper_configs():
    out = []
    for study in ("scalability", "adaptation"):
        folder = os.path.join(ROOT, "configs", "paper", study)
        out += [os.path.join(folder, f) for f in sorted(os.listdir(folder))
                if f.endswith(".textproto")]
    return out


def read_setting(path):
    """(robots, length_seconds) of a paper config (top-level fields)."""
    fields = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"^(robots|length_seconds):\s*([0-9.]+)", line)
            if m:
                fields[m.group(1)] = float(m.group(2))
    return int(fields["robots"]), fields["length_seconds"]


def robot_ticks(robots, length_seconds, budget=FULL_BUDGET):
    per_trial = robots * round(length_seconds * TICKS_PER_SECOND)
    evolution = (1 + budget["generations"]) * budget["population"] * budget["trials"]
    return per_trial * (evolution + budget["placements"])


def bench_cpus(count):
    """`count` CPUs to pin benches to, one each (the last this process may use first);
    None for every one where CPU affinity is not available (not Linux)."""
    if not hasattr(os, "sched_getaffinity"):
        return [None] * count
    cpus = sorted(os.sched_getaffinity(0), reverse=True)
    return [cpus[k % len(cpus)] for k in range(count)]


def run_pinned(cmds, cpus):
    """Runs the commands at once, command k on CPU cpus[k] (None: where the kernel puts
    it); returns their outputs. Unpinned, a bench lands on whichever core is free, and
    on a virtual machine cores can differ in speed by a quarter."""
    def pin(cpu):
        return None if cpu is None else (lambda: os.sched_setaffinity(0, {cpu}))
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              preexec_fn=pin(cpu)) for cmd, cpu in zip(cmds, cpus)]
    outs = []
    for cmd, p in zip(cmds, procs):
        out, err = p.communicate()
        if p.returncode != 0:
            raise subprocess.CalledProcessError(p.returncode, cmd, out, err)
        outs.append(out)
    return outs


def busy_cpu_seconds():
    """CPU seconds all processes of the machine have spent busy since boot (/proc/stat),
    or None where there is no /proc/stat."""
    try:
        with open("/proc/stat") as f:
            values = [int(v) for v in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    idle = values[3] + values[4]  # idle and iowait
    return (sum(values) - idle) / os.sysconf("SC_CLK_TCK")


class OtherLoad:
    """The share of the machine's CPU that processes other than this one and its children
    used while it was entered: what a bench had to share the cores with."""

    def __enter__(self):
        self.start = (time.monotonic(), busy_cpu_seconds(), self.own())
        return self

    def __exit__(self, *exc):
        wall, busy, own = time.monotonic(), busy_cpu_seconds(), self.own()
        if busy is None or self.start[1] is None or wall <= self.start[0]:
            self.share = None
            return
        others = (busy - self.start[1]) - (own - self.start[2])
        self.share = max(0.0, others / ((wall - self.start[0]) * (os.cpu_count() or 1)))

    @staticmethod
    def own():
        t = os.times()
        return t.user + t.system + t.children_user + t.children_system


BUSY_SHARE = 0.15  # above it, a projection is called a machine-was-busy overestimate


def busy_note(share):
    """A warning for a projection measured while other processes took `share` of the CPU,
    or "" when they took little (or it is unknown)."""
    if share is None or share <= BUSY_SHARE:
        return ""
    return (f"WARNING: the machine was busy: other processes used {100 * share:.0f} % of its "
            "CPU while the settings were benched, so this projection overestimates the study's "
            "time; bench again on an idle machine")


def project(forage_sim, workers, trials=1, profiles=None, rounds=1):
    """Per-setting robot-ticks, measured speed and projected seconds on `workers` cores.
    `profiles` maps an algorithm ("mpfa", "cpfa") to the model profile its settings run
    (default SPEC for both): each profile is benched at its own speed. Each setting is
    benched on all `workers` cores at once, one bench pinned to each, as the study runs
    them; its rate is their sum. With `rounds` > 1 every setting is benched once per
    round, the settings in turn, and its best round is kept: a short bench on a shared
    machine swings by a fifth, and only ever downwards."""
    settings = []
    for path in paper_configs():
        robots, length = read_setting(path)
        algorithm = os.path.basename(path).split("_")[0]
        profile = (profiles or {}).get(algorithm, "SPEC")
        cmd = [forage_sim, "bench", path, "--trials", str(trials)]
        if profile != "SPEC":
            cmd += ["--set", f"model.profile={profile}"]
        name = os.path.relpath(path, os.path.join(ROOT, "configs", "paper"))[:-len(".textproto")]
        settings.append(dict(name=name, robot_ticks=robot_ticks(robots, length), cmd=cmd, rate=0.0))
    cpus = bench_cpus(workers)
    with OtherLoad() as load:
        for _ in range(max(1, rounds)):
            for s in settings:
                outs = run_pinned([s["cmd"]] * workers, cpus)
                rate = sum(float(RATE.search(out).group(1)) for out in outs)
                s["rate"] = max(s["rate"], rate)
    for s in settings:
        del s["cmd"]
        s["seconds"] = s["robot_ticks"] / s["rate"]
    return dict(settings=settings, workers=workers,
                robot_ticks=sum(s["robot_ticks"] for s in settings),
                seconds=sum(s["seconds"] for s in settings), other_load=load.share,
                busy_note=busy_note(load.share))
