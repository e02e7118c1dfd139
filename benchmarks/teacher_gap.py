"""Where a trained model's greedy plans lose to a search teacher's: each field swapped between the two plans.

On ``--contexts`` validation contexts ``("validation", --seed, 0..N-1)`` of the model's own setting, the
model's greedy plan and the teacher's (``local_search`` at ``--budget`` simulations, search seed
``--teacher-seed``, as the imitation warm start asks it) are scored by the simulator; then, for every field
and every pair of fields, the model's plan with the teacher's values there, and the teacher's with the
model's: the points each field's decisions are worth. Then what the plans look like: robots used, the
main robot's share of the POIs, onboard classifications, co-driven legs and co-controlled captures. Last,
which POIs the plans give robots other than the main one: their share, and beside the main robot's POIs the
mean simulated end of their classification, distance from the base and points; and whether their choice
matters: the teacher's score when those POIs' decisions trade places with the same number of other POIs'
(the POIs nearest the base, or random ones, seeded), the robots' counts unchanged.

    .venv/bin/python benchmarks/teacher_gap.py RUN [--contexts 32] [--budget 200] [--seed 0] [--teacher-seed 5]
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np
import torch

import aehrl_core as ae
from aehrl_core.train.imitation import teach


def structure(plan: dict[str, np.ndarray]) -> list[float]:
    """Robots used, the main robot's share of the POIs, and the shares onboard, co-driven and co-captured."""
    counts = np.bincount(plan["robot"])
    return [float((counts > 0).sum()), float(counts.max() / counts.sum()), float(np.mean(plan["detect"] == 0)),
            float(np.mean(plan["nav"] > 0)), float(np.mean(plan["capture"] > 0))]


def _others(plan: dict[str, np.ndarray]) -> np.ndarray:
    """Per POI: whether the plan gives it to a robot other than the one with the most POIs."""
    robot = np.asarray(plan["robot"])
    return robot != np.bincount(robot).argmax()


def _from_base(context) -> np.ndarray:
    """Per POI: its distance from the base (m)."""
    bx, by = context.base
    return np.array([np.hypot(t.x - bx, t.y - by) for t in context.tasks])


def by_robot(scenario, context, compiled, plan: dict[str, np.ndarray]) -> np.ndarray:
    """Per POI: (on another robot than the main one, classification end s, distance from the base m, points)."""
    out, _ = scenario.run(compiled, plan, record=True)
    return np.column_stack([_others(plan), out.end, _from_base(context), compiled.points])


def moved(plan: dict[str, np.ndarray], context, rng: np.random.Generator | None) -> dict[str, np.ndarray]:
    """``plan`` with its other robots' POIs' decisions traded with those of the POIs nearest the base (no
    ``rng``), or of random POIs: every field of a POI moves with it, so each robot keeps its number of POIs."""
    others = np.flatnonzero(_others(plan))
    far = _from_base(context)
    chosen = rng.choice(len(far), len(others), replace=False) if rng is not None else np.argsort(far)[:len(others)]
    leave = sorted(set(others) - set(chosen), key=lambda t: far[t])
    take = sorted(set(chosen) - set(others), key=lambda t: far[t])
    out = {f: np.array(v, copy=True) for f, v in plan.items()}
    for a, b in zip(leave, take):
        for f in out:
            out[f][a], out[f][b] = plan[f][b], plan[f][a]
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="a trained model folder (or runs:/ URI)")
    parser.add_argument("--contexts", type=int, default=32)
    parser.add_argument("--budget", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0, help="validation stream seed")
    parser.add_argument("--teacher-seed", type=int, default=5)
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    trained = ae.load_policy(args.run)
    scenario, policy = trained.scenario, trained.policy
    keys = [("validation", args.seed, n) for n in range(args.contexts)]
    teacher = teach(scenario, [(k, "local_search", args.budget, args.teacher_seed, None) for k in keys])
    contexts = [scenario.context(*k) for k in keys]
    compiled = [scenario.compile(c) for c in contexts]
    with torch.no_grad():
        student = policy.choices(policy(policy.batch(contexts), greedy=True).actions)
    fields = list(teacher[0])

    def mean_score(plans) -> float:
        return float(np.mean([scenario.expected(c, p).score for c, p in zip(compiled, plans)]))

    base_s, base_t = mean_score(student), mean_score(teacher)
    print(f"{trained.name} ({args.run}) on {args.contexts} validation contexts of {scenario.name}: greedy "
          f"{base_s:.1f}, teacher local_search@{args.budget} {base_t:.1f}")
    print(f"{'fields swapped':<18}{'model + teacher':>17}{'teacher + model':>17}")
    for size in (1, 2):
        for swap in itertools.combinations(fields, size):
            mixed = [[{f: (b[f] if f in swap else a[f]) for f in fields} for a, b in zip(x, y)]
                     for x, y in ((student, teacher), (teacher, student))]
            print(f"{'+'.join(swap):<18}{mean_score(mixed[0]) - base_s:>+17.1f}{mean_score(mixed[1]) - base_t:>+17.1f}")
    print(f"{'plans':<10}{'robots':>8}{'main':>7}{'onboard':>9}{'co-driven':>11}{'co-captured':>13}")
    for name, plans in (("model", student), ("teacher", teacher)):
        cells = np.mean([structure(p) for p in plans], axis=0)
        print(f"{name:<10}{cells[0]:>8.2f}" + "".join(f"{v:>{w}.2f}" for v, w in zip(cells[1:], (7, 9, 11, 13))))
    print(f"{'POIs':<10}{'on others':>10}{'end: main / others (s)':>25}{'from base (m)':>18}{'points':>14}")
    for name, plans in (("model", student), ("teacher", teacher)):
        rows = np.concatenate([by_robot(scenario, *cc, p) for cc, p in zip(zip(contexts, compiled), plans)])
        other = rows[:, 0] > 0
        pairs = ["/".join(f"{rows[m, col].mean():.0f}" if m.any() else "-" for m in (~other, other))
                 for col in (1, 2, 3)]
        print(f"{name:<10}{other.mean():>10.3f}{pairs[0]:>25}{pairs[1]:>18}{pairs[2]:>14}")
    rng = np.random.default_rng(args.seed)
    for what, r in (("the POIs nearest the base", None), ("random POIs", rng)):
        change = mean_score([moved(p, c, r) for p, c in zip(teacher, contexts)]) - base_t
        print(f"the teacher's other robots on {what} instead: {change:+.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
