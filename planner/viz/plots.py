"""PNG plots of a plan (matplotlib, Agg backend; no display needed).

* :func:`plot_joints`: the 7 joints over time with their position limits (degrees) and the waypoints.
* :func:`plot_feasibility`: the chosen branch's feasibility map, psi over the path parameter s:
  infeasible arm angles shaded, the chosen psi(s) drawn over it, reference switches marked.
* :func:`plot_rates`: velocity, acceleration and jerk of every joint in deg/s, deg/s^2, deg/s^3 and
  as a fraction of its limit; waypoints marked.
* :func:`plot_speed`: the TCP speed along the path against the process speed, the blends
  shaded and every slowdown marked with the joint and limit that cause it.
"""

from __future__ import annotations

import os

import numpy as np

from kinematics import branch_index, branch_name
from kinematics.errors import InvalidArgumentError
from kinematics.validation import is_integer

from ..errors import OutputFileError
from ..io.atomic import as_file_path, atomic_path
from ..plan import Plan
from ..timing.process_speed import tcp_speed

__all__ = ["plot_joints", "plot_feasibility", "plot_rates", "plot_speed", "save_plots"]


def _plt():
    """matplotlib.pyplot on the Agg backend (imported on first use: it is slow to import)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _checked(plan, path) -> None:
    """Typed errors unless ``plan`` is a :class:`~planner.plan.Plan` and ``path`` a file path."""
    if not isinstance(plan, Plan):
        raise InvalidArgumentError(f"plan must be a Plan (from planner.plan), got {type(plan).__name__}", argument="plan")
    as_file_path(path)


def _save(plt, fig, path) -> str:
    """Write the figure to the PNG ``path`` atomically and close it."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=90, format="png")
    finally:
        plt.close(fig)
    return str(path)


def _waypoint_times(plan) -> list:
    """(time, waypoint index, whether the motion rests there) of each inner waypoint, from
    the trajectory's s and the path's :attr:`~planner.CartesianPath.waypoint_s`."""
    tr, cart = plan.trajectory, plan.cartesian
    s = np.asarray(tr.s)
    if not np.all(np.isfinite(s)) or len(s) < 2:
        return []
    out = []
    for w in range(1, len(cart.waypoints) - 1):
        k = int(np.searchsorted(s, cart.waypoint_s[w] - 1e-12))
        if k < len(s):
            out.append((float(tr.t[k]), w, bool(cart.stops[w])))
    return out


def _mark(ax, t, rests, label=None):
    """A waypoint's vertical line: dotted grey where the motion rests, faint where it passes."""
    ax.axvline(t, color="0.5" if rests else "0.8", lw=0.8, ls=":" if rests else "-", label=label)


def plot_joints(plan: Plan, path: str | os.PathLike) -> str:
    """The 7 joints over time with their position limits (degrees) and the waypoints into the PNG ``path``."""
    _checked(plan, path)
    plt = _plt()
    arm, tr = plan.arm, plan.trajectory
    fig, axes = plt.subplots(7, 1, figsize=(8, 11), sharex=True)
    marks = _waypoint_times(plan)
    for j, ax in enumerate(axes):
        qj = np.rad2deg(tr.q[:, j])
        ax.plot(tr.t, qj, color="C0", lw=1.5, label="joint")
        off, drawn = [], False  # a limit of a range wider than a turn over half a turn from the motion: said, not drawn
        for lim in np.rad2deg((arm.lower[j], arm.upper[j])):
            if arm.upper[j] - arm.lower[j] > 2 * np.pi and min(abs(lim - qj.min()), abs(lim - qj.max())) > 180.0:
                off.append(f"{lim:.0f}")
                continue
            ax.axhline(lim, color="C3", lw=1, ls="--", label=None if drawn else "position limit")
            drawn = True
        if off:
            ax.text(0.99, 0.05, f"limit {' and '.join(off)} deg off the plot", transform=ax.transAxes, ha="right",
                    fontsize=7, color="C3")
        for i, (t, _, rests) in enumerate(marks):
            _mark(ax, t, rests, "waypoint" if i == 0 else None)
        ax.set_ylabel(f"{arm.joint_label(j)} [deg]", fontsize=8 if arm.joint_names[j] != f"q{j + 1}" else None)
        ax.grid(alpha=0.3)
    for t, w, _ in marks:
        axes[0].annotate(f"w{w}", (t, 1.0), xycoords=("data", "axes fraction"), xytext=(2, 2),
                         textcoords="offset points", fontsize=7, color="0.4")
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{arm.name}: joints, position limits and waypoints", pad=14)
    axes[0].legend(loc="lower right", fontsize=7, ncol=3)
    fig.tight_layout()
    return _save(plt, fig, path)


def plot_feasibility(plan: Plan, path: str | os.PathLike, n_psi: int = 360) -> str:
    """psi (about each sample's reference) over s for the plan's branch (each sample's, where
    the path passes through singular points): grey where a joint limit is violated, red where
    only a keep-out zone blocks (a plan with zones)."""
    _checked(plan, path)
    if not is_integer(n_psi) or not 8 <= n_psi <= 3600:
        raise InvalidArgumentError(f"n_psi must be an integer in [8, 3600], got {n_psi!r}", argument="n_psi")
    plt = _plt()
    arm, jp = plan.arm, plan.path
    rows = np.array([branch_index(b) for b in jp.branch_of(np.arange(jp.n_samples))])  # per sample (crossings)
    grid = np.linspace(-np.pi, np.pi, n_psi, endpoint=False)
    joints_ok = np.zeros((jp.n_samples, n_psi), dtype=bool)
    zones_ok = np.ones((jp.n_samples, n_psi), dtype=bool)
    zones = tuple(getattr(plan, "keep_out", ()))
    for ref in ("z", "x"):
        m = jp.reference == ref
        if m.any():
            r, at = rows[m], np.flatnonzero(m)[:, None]
            sets = [(joints_ok, arm.feasible_arm_angles(jp.poses[m], ref))]
            if zones:
                sets.append((zones_ok, arm.feasible_arm_angles(jp.poses[m], ref, keep_out=zones, link_radius=plan.body)))
            for out, fa in sets:
                for cols in np.array_split(np.arange(n_psi), max(1, n_psi // 45)):  # (45, m, 8) at a time
                    inside = fa.contains(grid[cols, None])  # psi broadcasts over the samples
                    out[at, cols] = np.take_along_axis(inside, r[None, :, None], 2)[..., 0].T
    zones_ok |= ~joints_ok  # red only where the joints alone would be fine
    image = np.ones((n_psi, jp.n_samples, 3))
    image[~joints_ok.T] = (0.62, 0.62, 0.62)
    image[~zones_ok.T] = (0.93, 0.55, 0.55)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.imshow(image, origin="lower", aspect="auto", extent=[jp.s[0], jp.s[-1], -180, 180], interpolation="nearest")
    psi = np.rad2deg(jp.psi)
    jumps = np.abs(np.diff(psi)) > 180
    psi_plot = psi.copy()
    psi_plot[1:][jumps] = np.nan
    ax.plot(jp.s, psi_plot, color="C0", lw=2, label="chosen psi(s)")
    switches = np.flatnonzero(jp.reference[1:] != jp.reference[:-1]) + 1
    for i, k in enumerate(switches):
        ax.axvline(jp.s[k], color="C1", ls=":", lw=1.5, label="reference switch" if i == 0 else None)
    ax.set_xlabel("path parameter s (stretch index + fraction)")
    ax.set_ylabel("psi [deg] (about the sample's reference)")
    why = "grey = a joint limit is violated" + (", red = a keep-out zone blocks" if zones else "")
    ax.set_title(f"feasible arm angles of branch {branch_name(jp.branch)}\n{why}")
    ax.legend(loc="upper right")
    fig.tight_layout()
    return _save(plt, fig, path)


def plot_rates(plan: Plan, path: str | os.PathLike) -> str:
    """Velocity, acceleration and jerk of every joint into the PNG ``path``: in deg/s, deg/s^2 and
    deg/s^3 (left) and as a fraction of each joint's limit (right), from finite differences of
    the samples, with the waypoints marked."""
    _checked(plan, path)
    plt = _plt()
    arm, tr = plan.arm, plan.trajectory
    dt = tr.dt
    fig, axes = plt.subplots(3, 2, figsize=(13, 8), sharex=True)
    marks = _waypoint_times(plan)
    kinds = (("velocity", "deg/s", arm.max_velocity), ("acceleration", "deg/s²", arm.max_acceleration),
             ("jerk", "deg/s³", arm.max_jerk))
    for k, (name, unit, lim) in enumerate(kinds, start=1):
        fd = np.diff(tr.q, k, axis=0) / dt**k
        tt = tr.t[: len(fd)]
        physical, share = axes[k - 1]
        for j in range(7):
            physical.plot(tt, np.rad2deg(fd[:, j]), lw=1, color=f"C{j}", label=arm.joint_label(j))
            share.plot(tt, fd[:, j] / lim[j], lw=1, color=f"C{j}")
        for ax in (physical, share):
            for t, _, rests in marks:
                _mark(ax, t, rests)
            ax.grid(alpha=0.3)
        share.axhline(1, color="C3", ls="--", lw=1)
        share.axhline(-1, color="C3", ls="--", lw=1)
        physical.set_ylabel(f"{name} [{unit}]")
        share.set_ylabel(f"{name} / limit")
    axes[0, 0].set_title("joint rates (finite differences of the samples)")
    axes[0, 1].set_title("as a fraction of each joint's limit (dashed: the limit)")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=7, fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return _save(plt, fig, path)


def plot_speed(plan: Plan, path: str | os.PathLike) -> str:
    """The TCP speed (m/s) over the path's length (m) into the PNG ``path``: the process speed
    (with a ``cartesian_speed``) dashed, the blends shaded grey, the stops marked, and each
    slowdown of :attr:`Plan.report` shaded red with the joint and the limit that cause it."""
    _checked(plan, path)
    plt = _plt()
    tr, cart = plan.trajectory, plan.cartesian
    speed = plan.report.tcp_speed if plan.report is not None else tcp_speed(cart, tr.s, tr.dt)
    along = np.concatenate(([0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * tr.dt)))
    fig, ax = plt.subplots(figsize=(10, 3.6))
    ax.plot(along, speed, color="C0", lw=1.5, label="TCP speed")
    at = lambda s: np.interp(s, tr.s, along)  # noqa: E731  (metres along the path at s)
    for i, (lo, hi) in enumerate(cart.blend_s[cart.blend_radius > 0]):
        ax.axvspan(at(lo), at(hi), color="0.85", lw=0, label="blend" if i == 0 else None)
    for k in range(1, cart.n_stretches):
        ax.axvline(at(float(k)), color="0.3", lw=0.8, ls=":", label="stop" if k == 1 else None)
    if plan.report is not None:
        ax.axhline(plan.report.speed, color="k", lw=1, ls="--", label=f"process speed {plan.report.speed:g} m/s")
        for i, d in enumerate(plan.report.slowdowns):
            if d.limit == "ramp":
                continue
            ax.axvspan(at(d.s[0]), at(d.s[1]), color="C3", alpha=0.25, lw=0, label="slower" if i == 0 else None)
            why = d.limit if d.joint is None else f"{plan.arm.joint_label(d.joint - 1)} {d.limit}"
            ax.annotate(why, (at(0.5 * (d.s[0] + d.s[1])), d.speed), fontsize=7, ha="center", va="top", color="C3")
    ax.set_xlabel("distance along the path (m)")
    ax.set_ylabel("TCP speed (m/s)")
    ax.set_ylim(bottom=0)
    ax.set_title(f"{plan.arm.name}: TCP speed along the path"
                 + ("" if plan.report is None else f" ({100 * plan.report.share:.0f}% at the process speed)"))
    ax.legend(loc="lower center", fontsize=8, ncol=5)
    fig.tight_layout()
    return _save(plt, fig, path)


def save_plots(plan: Plan, directory: str | os.PathLike) -> list[str]:
    """Write joints.png, feasibility.png, rates.png and speed.png into ``directory``; returns the paths."""
    _checked(plan, ".")
    d = as_file_path(directory, name="directory")
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputFileError(f"cannot make the folder {d}: {exc.strerror or exc}", path=str(d)) from exc
    return [plot_joints(plan, d / "joints.png"), plot_feasibility(plan, d / "feasibility.png"), plot_rates(plan, d / "rates.png"),
            plot_speed(plan, d / "speed.png")]
