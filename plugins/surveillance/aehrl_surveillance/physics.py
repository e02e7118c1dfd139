"""The physics fidelity (docs/model.md §5): leg durations measured in a pymunk 2D world.

Only the legs change; the missions are then run by the same event loop as the kinematic
fidelity (:func:`aehrl_surveillance.simulator.run_events`).

What is modelled, per robot:

- The world is seen from above: a pymunk space with no gravity and no damping, and the robot
  a body of mass 1 kg and moment 1 kg m^2, so a force is an acceleration and a torque an
  angular acceleration. Robots do not interact (their bodies have no shapes, so they never
  collide): each follows its own legs on its own clock, and they share one space only so
  that one ``space.step`` moves them all. State carries over between legs (the position
  where it arrived, the heading).
- Driving: a PID on the position error toward the target, its output (the force) limited to
  the robot's thrust, then trimmed by a speed governor so that the next velocity stays within
  the table speed of the leg -- the speed the kinematic model uses: by the ``nav`` human's
  operator tier, auto on the return. The derivative acts on the measured velocity (the target
  is still, so ``de/dt = -v``; no derivative kick); the integral accumulates only while the
  output is unsaturated and within ``INTEGRAL_ZONE`` arrival tolerances of the target
  (anti-windup), where it hastens the last centimetres.
- Arrival: within ``config.arrive_tolerance`` of the target. The robot then holds at the
  POI for its capture, so the next leg starts from rest where it arrived.
- A robot type with ``turns_in_place`` (UGV) first turns to face its target, with a PID on
  the heading error (angular acceleration within ``YAW.limit``, yaw rate within
  ``config.turn_rate``), until it faces the target within ``HEADING_TOLERANCE``; then it
  drives. It starts the mission facing +x (angle 0).
- A robot type with ``flies`` (UAV) is holonomic in the plane (no turning; it flies its legs
  at hover altitude, which is not simulated while it cruises), takes off once to
  ``config.hover_altitude`` before its first leg and lands once after its return: a 1-D body
  in a second space with gravity, thrust = hover feed-forward + a PID on the altitude error,
  vertical acceleration within ``ALTITUDE.limit`` and speed within ``config.climb_rate``.
  Take-off ends within the arrival tolerance of the hover altitude, landing within it of the
  ground. Every UAV climbs alike, so both are simulated once (and cached).

Gains. Every loop is critically damped at a natural frequency ``w``: ``kp = w^2``,
``kd = 2 w``, ``ki = 0.1 w^3``. ``w`` is the loop's nominal value (1 rad/s for position, 3 for
heading, 1.5 for altitude), lowered for the leg where needed so that ``w * peak / limit <= 2.5``
(``peak``: the cap, or less on a leg too short to reach it) -- the approach from full speed then
never asks for more braking than the limit gives, so no leg overshoots its target or sweeps
through the tolerance at speed -- and so that ``w * dt <= 0.5``, which keeps the discrete loop
(a double pole at ``1 - w dt``) stable and smooth at any ``config.dt``. Thrust: 6 m/s^2 for a
UAV (a multirotor tilting about 30 degrees), 2 m/s^2 for a UGV. At the defaults a leg then
takes 2.5 to 8.5 s more than distance / speed (accelerating, and the approach tail; the most
for the fastest legs, a UAV at 22 m/s or a UGV at 9 m/s); a UGV adds its turn, up to
``pi / turn_rate`` plus about 1 s; a UAV about 11 s each for take-off and landing.

Speed. The loops run on plain floats inside generators, one per robot, that set a force and
yield once per step; the step loop is the whole cost of the fidelity. The body's velocity is
read only after a step in which a force acted (with nothing else acting on the body it is
unchanged otherwise), and cruising at the cap applies no force, so a cruising step costs one
position read. Every step is ``config.dt``; a leg lasts a whole number of steps. Nothing is
random: the same inputs give the same legs.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Generator, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pydantic import Field

from aehrl_core.domain.base import StrictModel
from aehrl_surveillance.simulator import CompiledContext

if TYPE_CHECKING:
    import pymunk

#: gravity of the vertical world, m/s^2
GRAVITY = 9.81
#: UGV heading error that counts as facing the target, rad
HEADING_TOLERANCE = 0.01
#: largest ``w * peak speed / limit``: braking from full speed stays within the limit (no overshoot)
BRAKING = 2.5
#: largest ``w * dt``: the discrete loop stays well damped
STABILITY = 0.5
#: ``ki = INTEGRAL * w^3``
INTEGRAL = 0.1
#: the integral acts within this many tolerances of the target
INTEGRAL_ZONE = 4.0
#: a leg that needs more steps than this many times (its kinematic time + 60 s) is an error
STEP_BUDGET = 20.0


class PhysicsConfig(StrictModel):
    """Parameters of the pymunk world of the physics fidelity (docs/model.md §5)."""

    dt: float = Field(0.05, gt=0, le=1.0)  #: physics step, seconds
    arrive_tolerance: float = Field(0.5, gt=0)  #: metres from the target that count as arrived
    hover_altitude: float = Field(30.0, gt=0)  #: UAV cruise altitude, metres
    climb_rate: float = Field(3.0, gt=0)  #: UAV vertical speed limit, m/s
    turn_rate: float = Field(1.0, gt=0)  #: UGV yaw-rate limit, rad/s


@dataclass(frozen=True)
class Loop:
    """One PID loop: its nominal natural frequency (rad/s) and its output limit (an acceleration)."""

    omega: float
    limit: float

    def gains(self, cap: float, distance: float, dt: float) -> tuple[float, float, float]:
        """``(kp, ki, kd)`` for a leg of ``distance`` with its rate capped at ``cap``, at step ``dt``.

        The braking rule uses the fastest the leg can go: ``cap``, or on a short leg the speed
        reached accelerating over half of it and braking over the other half.
        """
        peak = min(cap, math.sqrt(self.limit * distance)) if distance > 0 else cap
        w = min(self.omega, BRAKING * self.limit / peak, STABILITY / dt)
        return w * w, INTEGRAL * w ** 3, 2.0 * w


#: position loop of a flying robot (m/s^2)
AERIAL = Loop(omega=1.0, limit=6.0)
#: position loop of a ground robot (m/s^2)
GROUND = Loop(omega=1.0, limit=2.0)
#: heading loop of a robot that turns in place (rad/s^2)
YAW = Loop(omega=3.0, limit=4.0)
#: altitude loop of a flying robot (m/s^2 beyond the hover thrust)
ALTITUDE = Loop(omega=1.5, limit=2.0)
_DONE = object()  #: what ``next`` gives for a finished mission


def physics_legs(compiled: CompiledContext, routes: Sequence[Sequence[int]], nav: Sequence[int],
                 config: PhysicsConfig) -> list[list[float]]:
    """Leg durations per robot, as :func:`~aehrl_surveillance.simulator.kinematic_legs` gives them.

    Per robot: the time to each POI of its route, then back to the base; ``[0.0]`` for a robot
    with no tasks. A UAV's first leg includes its take-off, its return leg its landing.
    """
    import pymunk  # defers pymunk: a scenario loads this module for PhysicsConfig, only this fidelity steps a world

    xy = [(t.x, t.y) for t in compiled.context.tasks] + [tuple(compiled.context.base)]
    base, tiers = compiled.base, compiled.operator_tier
    space = pymunk.Space()
    legs: list[list[float]] = []
    running = []
    for r, route in enumerate(routes):
        out: list[float] = []
        legs.append(out)
        if not route:
            out.append(0.0)
            continue
        kind = compiled.robot_types[r]
        speeds = compiled.speeds[r]
        caps = [speeds[1 if nav[t] < 0 else tiers[nav[t]]] for t in route] + [speeds[1]]
        targets = [xy[t] for t in route] + [xy[base]]
        body = pymunk.Body(1.0, 1.0)
        body.position = xy[base]
        space.add(body)
        running.append(_mission(body, targets, caps, AERIAL if kind.flies else GROUND, kind.turns_in_place,
                                config, out))
    while running:  # one physics step for every robot still on its way
        running = [mission for mission in running if next(mission, _DONE) is not _DONE]
        space.step(config.dt)
    take_off = _vertical(0.0, config.hover_altitude, config) * config.dt
    landing = _vertical(config.hover_altitude, 0.0, config) * config.dt
    for r, route in enumerate(routes):
        if route and compiled.robot_types[r].flies:
            legs[r][0] += take_off
            legs[r][-1] += landing
    return legs


def _mission(body: pymunk.Body, targets: Sequence[tuple[float, float]], caps: Sequence[float], loop: Loop,
             turns: bool, config: PhysicsConfig, out: list[float]) -> Iterator[None]:
    """One robot's legs through ``targets`` at speeds ``caps``; appends each leg's duration to ``out``.

    A generator that sets the body's force or torque and yields once per physics step; the
    caller steps the space. A leg that ends starts the next one within the same step.
    """
    tol2 = config.arrive_tolerance ** 2
    for target, cap in zip(targets, caps):
        steps = 0
        if turns:
            x, y = body.position
            if (target[0] - x) ** 2 + (target[1] - y) ** 2 > tol2:
                steps += yield from _turn(body, math.atan2(target[1] - y, target[0] - x), config)
        steps += yield from _drive(body, target, cap, loop, config)
        body.velocity = (0.0, 0.0)  # holds at the POI for the capture
        body.angular_velocity = 0.0
        out.append(steps * config.dt)


def _drive(body: pymunk.Body, target: tuple[float, float], cap: float, loop: Loop,
           config: PhysicsConfig) -> Generator[None, None, int]:
    """Drive ``body`` to ``target`` at most at ``cap`` m/s; returns the steps until it arrived."""
    dt = config.dt
    tx, ty = target
    tol2 = config.arrive_tolerance ** 2
    zone2 = (INTEGRAL_ZONE * config.arrive_tolerance) ** 2
    x, y = body.position
    distance = math.hypot(tx - x, ty - y)
    kp, ki, kd = loop.gains(cap, distance, dt)
    a_max = loop.limit
    a_max2, cap2 = a_max * a_max, cap * cap
    budget = int(STEP_BUDGET * (distance / cap + 60.0) / dt)
    ix = iy = 0.0
    pushed = True
    for steps in range(budget):
        x, y = body.position
        ex, ey = tx - x, ty - y
        e2 = ex * ex + ey * ey
        if e2 <= tol2:
            return steps
        if pushed:  # after a step without force the velocity is unchanged: nothing else acts on the body
            vx, vy = body.velocity
        ax = kp * ex + ki * ix - kd * vx
        ay = kp * ey + ki * iy - kd * vy
        a2 = ax * ax + ay * ay
        if a2 > a_max2:
            k = a_max / math.sqrt(a2)
            ax, ay = ax * k, ay * k
        elif e2 < zone2:
            ix += ex * dt
            iy += ey * dt
        nx, ny = vx + ax * dt, vy + ay * dt  # speed governor: the next velocity within the cap
        n2 = nx * nx + ny * ny
        if n2 > cap2:
            k = cap / math.sqrt(n2)
            ax, ay = (nx * k - vx) / dt, (ny * k - vy) / dt
        pushed = ax * ax + ay * ay > 1e-18  # below: rounding noise of the governor while cruising
        if pushed:
            body.force = (ax, ay)
        yield
    raise RuntimeError(f"physics: no arrival at {target} within {budget} steps (cap {cap} m/s, now at "
                       f"{tuple(body.position)})")


def _pid_1d(error: float, rate_now: float, integral: float, gains: tuple[float, float, float], a_max: float,
            rate: float, dt: float, tol: float) -> tuple[float, float]:
    """One step of a 1-D PID: output saturated at ``a_max``, integrating only near the target and
    unsaturated, and governed so the next rate stays within ``rate``. Returns (command, integral)."""
    kp, ki, kd = gains
    a = kp * error + ki * integral - kd * rate_now
    if abs(a) > a_max:
        a = math.copysign(a_max, a)
    elif abs(error) < INTEGRAL_ZONE * tol:
        integral += error * dt
    if abs(rate_now + a * dt) > rate:
        a = (math.copysign(rate, rate_now + a * dt) - rate_now) / dt
    return a, integral


def _turn(body: pymunk.Body, heading: float, config: PhysicsConfig) -> Generator[None, None, int]:
    """Turn ``body`` in place to face ``heading`` (rad); returns the steps it took, then it stops turning."""
    dt, rate = config.dt, config.turn_rate
    delta = heading - body.angle
    kp, ki, kd = YAW.gains(rate, abs(math.atan2(math.sin(delta), math.cos(delta))), dt)
    a_max = YAW.limit
    budget = int(STEP_BUDGET * (math.pi / rate + 60.0) / dt)
    integral = 0.0
    for steps in range(budget):
        delta = heading - body.angle
        error = math.atan2(math.sin(delta), math.cos(delta))
        if abs(error) <= HEADING_TOLERANCE:
            body.angular_velocity = 0.0
            return steps
        alpha, integral = _pid_1d(error, body.angular_velocity, integral, (kp, ki, kd), a_max, rate, dt,
                                  HEADING_TOLERANCE)  # yaw-rate governed
        body.torque = alpha
        yield
    raise RuntimeError(f"physics: turn to {heading:.3f} rad not done within {budget} steps")


def _vertical(start: float, target: float, config: PhysicsConfig) -> int:
    """Physics steps for a UAV to climb or descend from altitude ``start`` to ``target`` (m)."""
    return _vertical_steps(start, target, config.dt, config.arrive_tolerance, config.climb_rate)


@functools.lru_cache(maxsize=64)
def _vertical_steps(start: float, target: float, dt: float, tol: float, rate: float) -> int:
    import pymunk  # defers pymunk: see physics_legs

    space = pymunk.Space()
    space.gravity = (0.0, -GRAVITY)
    body = pymunk.Body(1.0, float("inf"))
    body.position = (0.0, start)
    space.add(body)
    kp, ki, kd = ALTITUDE.gains(rate, abs(target - start), dt)
    a_max = ALTITUDE.limit
    budget = int(STEP_BUDGET * (abs(target - start) / rate + 60.0) / dt)
    integral = 0.0
    for steps in range(budget):
        error = target - body.position.y
        if abs(error) <= tol:
            return steps
        a, integral = _pid_1d(error, body.velocity.y, integral, (kp, ki, kd), a_max, rate, dt, tol)  # climb-rate governed
        body.force = (0.0, GRAVITY + a)  # hover feed-forward plus the PID
        space.step(dt)
    raise RuntimeError(f"physics: altitude {target} m not reached from {start} m within {budget} steps")
