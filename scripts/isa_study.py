"""Does the teacher's arithmetic depend on the CPU's instruction set, and what would removing that cost?

The study behind paper.md ("What is reproducible where"). For each setting (environment variables read when torch loads,
oneDNN on or off, a float32 or float64 network) it runs, in a fresh interpreter per ATen CPU capability
(``ATEN_CPU_CAPABILITY`` = default, avx2, avx512):

- a teacher experiment, `experiments.run_interpolation` on ``RunConfig(interpolation_episodes=N)``, one
  seed, one reading, torch on one thread, and compares its rows with those of the same setting under the
  other capabilities and with the plain setting under this CPU's own capability (first differing episode);
- a scripted run of CMDP episodes: the teacher acts (a forward pass) and learns (one batch-64 update per
  CMDP step past learning_starts), but the actions come from a seeded generator, so every setting trains the
  same students on the same tasks. Its time per episode differs between settings only by the teacher's
  arithmetic, and a digest of the teacher's weights at its end says whether that arithmetic is the same
  under every capability, bit for bit (rows can agree while the weights already differ).

    python scripts/isa_study.py                  # the table of paper.md ("What is reproducible where") (15-40 minutes)
    python scripts/isa_study.py --episodes 100   # a shorter run

Nothing here is imported by curgen; it reads curgen's public functions only.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import subprocess
import sys
import time
from pathlib import Path

CAPABILITIES = ("default", "avx2", "avx512")
SETTINGS: dict[str, dict] = {
    "plain": {"env": {}},
    "MKL_CBWR=COMPATIBLE": {"env": {"MKL_CBWR": "COMPATIBLE"}},
    "MKL_CBWR=AVX2": {"env": {"MKL_CBWR": "AVX2"}},
    "MKL_CBWR=AVX512": {"env": {"MKL_CBWR": "AVX512"}},
    "MKL_CBWR=AVX2 strict": {"env": {"MKL_CBWR": "AVX2,STRICT"}},
    "oneDNN off": {"env": {}, "mkldnn": False},
    "MKL_CBWR=COMPATIBLE + oneDNN off": {"env": {"MKL_CBWR": "COMPATIBLE"}, "mkldnn": False},
    "float64 network": {"env": {}, "float64": True},
    "float64 network + MKL_CBWR=COMPATIBLE": {"env": {"MKL_CBWR": "COMPATIBLE"}, "float64": True},
}
"""Setting name -> environment, oneDNN switch and network precision."""


# --------------------------------------------------------------------------------------------------------
# Worker: one setting under one capability, in its own interpreter


def _float64_network() -> None:
    """Run the teacher's network, targets, loss and Adam in float64: parameters are created as float64 and
    every input is cast up on entry (the replay buffer and observations stay float32)."""
    import torch

    from curgen.teachers import dqn as tm

    torch.set_default_dtype(torch.float64)
    forward = tm.TwoStreamQNetwork.forward

    def forward64(self, q_features, task_features):
        return forward(self, q_features.to(torch.float64), task_features.to(torch.float64))

    tm.TwoStreamQNetwork.forward = forward64


class _ScriptedTeacher:
    """A DQN teacher that computes its action-values and learns as usual, but executes pre-drawn actions:
    the same students and tasks under every setting, so that timings compare only the teacher's arithmetic."""

    def __init__(self, teacher, seed: int) -> None:
        import numpy as np

        self.teacher, self.rng = teacher, np.random.default_rng(seed)
        self.learning = True

    @property
    def epsilon(self) -> float:
        return self.teacher.epsilon

    def act(self, obs, info, explore=True):
        self.teacher.q_values(obs, info)
        return int(self.rng.integers(10))

    def observe(self, *args):
        return self.teacher.observe(*args)


def _scripted(episodes: int, warmup: int) -> dict:
    """CPU and wall milliseconds per CMDP episode of the scripted workload after ``warmup`` episodes, and
    the sha256 of the teacher's online weights at the end."""
    from curgen.cmdp import CurriculumEnv, run_episode
    from curgen.config import TeacherConfig
    from curgen.teachers.dqn import DQNTeacher

    env = CurriculumEnv(reading="literal", seed=0)
    policy = _ScriptedTeacher(DQNTeacher(TeacherConfig(), planned_steps=6 * (warmup + episodes), seed=0), 0)
    for _ in range(warmup):
        run_episode(env, policy)
    cpu, wall, steps = time.process_time(), time.perf_counter(), 0
    for _ in range(episodes):
        steps += len(run_episode(env, policy))
    cpu_ms, wall_ms = 1000 * (time.process_time() - cpu) / episodes, 1000 * (time.perf_counter() - wall) / episodes
    weights = hashlib.sha256()
    for tensor in policy.teacher.online.state_dict().values():
        weights.update(tensor.numpy().tobytes())
    return {"cpu_ms": cpu_ms, "wall_ms": wall_ms, "steps": steps, "weights": weights.hexdigest()[:16]}


def worker(args: argparse.Namespace) -> None:
    setting = SETTINGS[args.setting]
    import torch

    torch.set_num_threads(1)
    if setting.get("mkldnn") is False:
        torch.backends.mkldnn.enabled = False
    if setting.get("float64"):
        _float64_network()
    from curgen.config import RunConfig
    from curgen.run.machine import machine_info
    from curgen.studies.experiments import run_interpolation

    out: dict = {"machine": machine_info()}
    if args.episodes:
        buffer = io.StringIO()
        run_interpolation(RunConfig(interpolation_episodes=args.episodes), args.reading, args.seed).to_csv(
            buffer, index=False, lineterminator="\n")
        out["rows"] = buffer.getvalue().splitlines()[1:]
    if args.timed:
        out["scripted"] = _scripted(args.timed, warmup=20)
    print(json.dumps(out))


# --------------------------------------------------------------------------------------------------------
# Driver


def _run(setting: str, capability: str, args: argparse.Namespace, episodes: int, timed: int) -> dict:
    env = {**os.environ, **SETTINGS[setting]["env"], "ATEN_CPU_CAPABILITY": capability}
    command = [sys.executable, __file__, "--worker", "--setting", setting, "--episodes", str(episodes),
               "--timed", str(timed), "--reading", args.reading, "--seed", str(args.seed)]
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.splitlines()[-1])


def first_difference(rows: list[str], other: list[str]) -> int | None:
    """Index of the first episode whose row differs, or None if the runs are identical."""
    for i, (a, b) in enumerate(zip(rows, other, strict=True)):
        if a != b:
            return i
    return None


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=300, help="CMDP episodes of the teacher experiment")
    parser.add_argument("--timed", type=int, default=100, help="CMDP episodes of the scripted run, timed")
    parser.add_argument("--repeats", type=int, default=3, help="timings per setting; the fastest counts")
    parser.add_argument("--reading", default="literal")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--settings", default=",".join(SETTINGS), help="comma-separated names of SETTINGS")
    parser.add_argument("--json", type=Path, help="also write every measurement here")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--setting", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        worker(args)
        return
    names = args.settings.split(",")
    unknown = [n for n in names if n not in SETTINGS]
    if unknown:
        parser.exit(2, f"settings {unknown} are unknown: choose from {list(SETTINGS)}\n")

    results: dict = {}
    for name in names:
        outs = {c: _run(name, c, args, args.episodes, args.timed) for c in CAPABILITIES}
        timings = [_run(name, "avx512", args, 0, args.timed)["scripted"] for _ in range(args.repeats - 1)]
        timings.append(outs["avx512"]["scripted"])
        results[name] = {"rows": {c: o["rows"] for c, o in outs.items()},
                         "weights": {c: o["scripted"]["weights"] for c, o in outs.items()},
                         "timing": min(timings, key=lambda t: t["cpu_ms"]), "timings": timings}
        print(f"{name}: done", file=sys.stderr, flush=True)
    machine = _run("plain", "avx512", args, 0, 0)["machine"]
    reference = results["plain"]["rows"]["avx512"] if "plain" in results else None
    base_ms = results["plain"]["timing"]["cpu_ms"] if "plain" in results else None
    base_weights = results["plain"]["weights"]["avx512"] if "plain" in results else None

    print(f"CPU: {machine['cpu_model']} ({machine['cpu_vendor']}, family {machine['cpu_family']}, model "
          f"{machine['cpu_model_number']}); torch {machine['torch']}, MKL {machine.get('mkl', '?')}, oneDNN "
          f"{machine.get('onednn', '?')}; interpolation, {args.episodes} episodes, seed {args.seed}, "
          f"{args.reading}; timing: {args.timed} scripted CMDP episodes, fastest of {args.repeats}, CPU time, "
          "ATEN_CPU_CAPABILITY=avx512\n")
    print("| setting | rows identical across default, avx2, avx512? | weights identical across them? | "
          "first differing episode vs plain (default, avx2, avx512) | ms per CMDP episode | overhead |")
    print("|---|---|---|---|---|---|")
    for name, result in results.items():
        runs = result["rows"]
        firsts = {c: first_difference(runs["avx512"], runs[c]) for c in CAPABILITIES if c != "avx512"}
        same = all(f is None for f in firsts.values())
        identical = "yes" if same else "no (" + ", ".join(
            f"{c}: {'same' if f is None else f'ep. {f}'}" for c, f in firsts.items()) + ")"
        vs_plain = "-" if reference is None else ", ".join(
            "none" if (f := first_difference(reference, runs[c])) is None else str(f) for c in CAPABILITIES)
        weights = result["weights"]
        same_weights = "yes" if len(set(weights.values())) == 1 else "no"
        if same_weights == "yes" and weights["avx512"] == base_weights and name != "plain":
            same_weights += " (as plain's)"
        ms = result["timing"]["cpu_ms"]
        overhead = "" if base_ms is None else f"{100 * (ms / base_ms - 1):+.0f}%"
        print(f"| {name} | {identical} | {same_weights} | {vs_plain} | {ms:.1f} | {overhead} |")
    digest = {n: {c: hashlib.sha256("\n".join(r).encode()).hexdigest()[:12] for c, r in res["rows"].items()}
              for n, res in results.items()}
    print("\nrow digests (sha256 of the CSV rows):", json.dumps(digest))
    print("weight digests:", json.dumps({n: res["weights"] for n, res in results.items()}))
    if args.json:
        args.json.write_text(json.dumps({"machine": machine, "results": results}, indent=1))


if __name__ == "__main__":
    main()
