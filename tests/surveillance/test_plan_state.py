"""Plan-state features (docs/model.md §6.6) on a context small enough to compute by hand: two robots, two humans.

Base (0, 0) in a 2000 m square. H1: skill 0.7 (high tier), H2: skill 0.2 (low tier). R1 a UAV, R2 a
UGV. T1 (300, 400) medium, T2 (600, 800) easy, T3 (0, 100) hard. Decisions: R1 gets T1 and T2, R2
gets T3; H1 co-drives to T1, T2 is reached alone, H2 co-drives to T3; T1 is captured alone, H2
co-captures T2, H1 co-captures T3.

By hand (robots.py's tables):
- R1's nearest-neighbour route is T1 (500 m from the base) then T2 (500 m from T1); R2's is T3 (100 m).
- Leg times: T1 at H1's high-tier UAV speed 22 m/s: 500/22 = 22.7273 s; T2 alone at 15 m/s:
  33.3333 s; T3 at H2's low-tier UGV speed 4 m/s: 25 s.
- Arrival: T1 22.7273 s; T2 22.7273 + 10 (capture at T1) + 33.3333 = 66.0606 s; T3 25 s.
  Image ready 10 s later: 32.7273, 76.0606, 35.
- Quality: T1 the UAV's auto medium (index 1); T2 the UAV with a low-tier capturer: low (0); T3 the
  UGV with a high-tier capturer: high (3). t_bar (medium/medium 95, low/easy 45, high/hard 95),
  onboard success 0.4, 0.5, 0.4.
- R1: 2 tasks (x 2/3 robots per task = 1.3333), route 500 + 500 + 1000 back = 2000 m (1.0 of the
  area), back at 76.0606 + 1000/15 = 142.7273 s. R2: 1 task (0.6667), 100 + 100 = 200 m (0.1),
  back at 35 + 100/6 = 51.6667 s.
- H1's jobs: co-drive [0, 22.7273], co-capture [25, 35]: 32.7273 s committed; busy share before
  them 0 and 22.7273/300 = 0.0757576 (mean 0.0378788); E_w 0.5 and
  -2.47 u^2 + 2.22 u + 0.5 = 0.654006 (mean 0.577003); fatigue 1; last job ends at 35 s.
- H2's jobs: co-drive [0, 25], co-capture [66.0606, 76.0606]: 35 s; shares 0 and 25/300 = 0.083333
  (mean 0.0416667); E_w 0.5 and 0.667847 (mean 0.583924); fatigue 1; last end 76.0606 s.
"""

from __future__ import annotations

import torch

from aehrl_core.models.batch import ContextBatch

CONTEXT = {
    "area": [2000.0, 2000.0], "base": [0.0, 0.0],
    "humans": [{"id": "H1", "cognitive": 0.5, "skill": 0.7}, {"id": "H2", "cognitive": 0.3, "skill": 0.2}],
    "robots": [{"id": "R1", "type": "uav"}, {"id": "R2", "type": "ugv"}],
    "tasks": [{"id": "T1", "x": 300.0, "y": 400.0, "difficulty": "medium"},
              {"id": "T2", "x": 600.0, "y": 800.0, "difficulty": "easy"},
              {"id": "T3", "x": 0.0, "y": 100.0, "difficulty": "hard"}],
}
#: index convention of IndexedPlan: robots 0..; humans 1.. with 0 the auto token
DECISIONS = {"robot": [0, 0, 1], "nav": [1, 0, 2], "capture": [0, 2, 1]}
H = 3600.0


def state_of(scenario, context: dict, fields=("robot", "nav", "capture")):
    import aehrl_core as ae

    ctx = ae.load_context(context)
    batch = ContextBatch.from_contexts(scenario, [ctx])
    decisions = {f: torch.tensor([DECISIONS[f]]) for f in fields}
    return scenario.plan_state(batch.plan_inputs, decisions)


def close(got: torch.Tensor, want: list) -> None:
    assert torch.allclose(got, torch.tensor(want, dtype=got.dtype), atol=1e-5), (got, want)


def test_plan_state_by_hand(setting_a):
    state = state_of(setting_a, CONTEXT)
    tasks = state.tasks[0]
    close(tasks[:, 0], [1, 1, 1])  # robot known
    close(tasks[:, 1], [0, 0.5, 0])  # route position / the robot's tasks
    close(tasks[:, 2], [0.25, 0.25, 0.05])  # leg / area
    close(tasks[:, 3], [22.7273 / H, 66.0606 / H, 25 / H])  # arrival
    close(tasks[:, 4], [32.7273 / H, 76.0606 / H, 35 / H])  # image ready
    close(tasks[:, 5:8], [[1, 1, 1], [1, 0, 1], [1, 1, 1]])  # nav known, co-driven, capture known
    close(tasks[:, 8], [1 / 3, 0, 1])  # quality index / 3
    close(tasks[:, 9], [0.95, 0.45, 0.95])  # t_bar / 100
    close(tasks[:, 10], [0.4, 0.5, 0.4])  # onboard success
    close(tasks[:, 11], [0, 0, 0])  # no deadline
    close(state.robots[0], [[4 / 3, 1.0, 142.7273 / H], [2 / 3, 0.1, 51.6667 / H]])
    close(state.humans[0], [[32.7273 / H, 4 / 3, 0.0378788, 0.577003, 1.0, 35 / H],
                            [35 / H, 4 / 3, 0.0416667, 0.583924, 1.0, 76.0606 / H]])
    close(state.ready[0], [32.7273, 76.0606, 35])
    start, seconds = state.jobs["detect"]
    close(seconds[0], [95, 45, 95])
    close(state.jobs["nav"][1][0], [22.7273, 33.3333, 25])


def test_before_capture_is_known_the_auto_quality_is_assumed(setting_a):
    state = state_of(setting_a, CONTEXT, fields=("robot", "nav"))
    close(state.tasks[0, :, 7], [0, 0, 0])
    close(state.tasks[0, :, 8], [1 / 3, 1 / 3, 2 / 3])  # UAV auto medium, UGV auto upper medium
    close(state.humans[0, :, 0], [22.7273 / H, 25 / H])  # only the co-driving legs are committed


def test_a_deadline_gives_the_slack_after_the_classification(setting_a):
    state = state_of(setting_a.replace(deadline_s=1800.0), CONTEXT)
    close(state.tasks[0, :, 11], [(1800 - 32.7273 - 95) / H, (1800 - 76.0606 - 45) / H, (1800 - 35 - 95) / H])


def test_renaming_ids_changes_nothing(setting_a):
    renamed = {**CONTEXT,
               "humans": [{**h, "id": f"op-{n}"} for n, h in enumerate(CONTEXT["humans"])],
               "robots": [{**r, "id": f"bot-{n}"} for n, r in enumerate(CONTEXT["robots"])],
               "tasks": [{**t, "id": f"poi-{n}"} for n, t in enumerate(CONTEXT["tasks"])]}
    first, second = state_of(setting_a, CONTEXT), state_of(setting_a, renamed)
    for name in ("tasks", "humans", "robots", "ready"):
        assert torch.equal(getattr(first, name), getattr(second, name)), name


def test_routes_are_the_route_planners(setting_a):
    """The batched nearest-neighbour routes visit every robot's tasks in the planner's order."""
    from aehrl_surveillance.plan_state import nearest_neighbour_routes

    contexts = [setting_a.context("evaluation", 0, n) for n in range(8)]
    batch = ContextBatch.from_contexts(setting_a, contexts)
    robot = torch.randint(0, 7, (8, 50), generator=torch.Generator().manual_seed(0))
    position, _ = nearest_neighbour_routes(batch.plan_inputs["xy"], batch.plan_inputs["base"], robot, 7)
    for n, ctx in enumerate(contexts):
        want = setting_a.routes_for(setting_a.compile(ctx), robot[n].tolist())
        got = [sorted((t for t in range(50) if robot[n, t] == r), key=lambda t: int(position[n, t]))
               for r in range(7)]
        assert got == want, n
