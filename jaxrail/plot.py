"""Pictures of stability studies and simulations.

Linear studies: root locus, stability map, critical speed against a parameter, design history. First-order model
(52,8): time histories, bifurcation diagram, wheel forces.

A side module (the core never imports it): each function returns a :class:`matplotlib.figure.Figure` built
without pyplot's global state, so it works in scripts (``fig.savefig("map.png")``), notebooks and the CLI
(``--plot FILE.png``). Every axis names its unit (SI, ``[-]`` for a dimensionless group, ``[W]`` and ``[W/ell]``
for the dimensionless speed and eigenvalues of (54,23b)); a colour bar whose colours are clipped says where; a
legend lists only what the figure shows.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from .vehicle.fields import BOGIE_VEHICLE_FIELDS, SUSPENDED_FIELDS, VEHICLE_FIELDS

__all__ = ["root_locus", "stability_map", "critical_speed_curve", "tune_history", "mode_branches", "time_history",
           "bifurcation", "limit_cycles", "wheel_forces"]

_COORDS = ("lateral v", "roll phi", "yaw psi")

# units of the quantities a sweep or a design can be over: the fields of the vehicle classes (their tables, SI;
# dotted through a model: "vehicle.yaw_damper_rate"), the derived names of a Vehicle, the dimensionless groups of
# (54,23b) ("-")
_UNITS = {k: f.unit for table in (BOGIE_VEHICLE_FIELDS, SUSPENDED_FIELDS, VEHICLE_FIELDS) for k, f in table.items()}
_UNITS.update({
    "semi_wheelbase": "m", "wheelbase": "m", "mu": "-", "effective_conicity": "-",
    "C": "-", "A": "-", "Gamma": "-", "m_psi": "-", "m_phi": "-", "m_vphi": "-", "k_phi": "-",
    "W": "m/s", "ell": "m",
})

# the critical speed each of jaxrail's speed functions returns (label of the axis or colour bar)
_SPEED_LABELS = {
    "critical_speed": ("critical speed V_c", "W"),
    "critical_speed_physical": ("critical speed V_c", "m/s"),
    "linear_critical_speed": ("critical speed V_c", "m/s"),
    "ramp_down_critical_speed": ("critical speed V_c", "m/s"),
}


def _unit(name: str, units: dict | None = None) -> str | None:
    """The unit of a named quantity (``units`` first, then jaxrail's own names; a dotted name by its last part)."""
    if units and name in units:
        return units[name]
    return _UNITS.get(name.rsplit(".", 1)[-1])


def _labelled(name: str, unit: str | None) -> str:
    return f"{name} [{unit}]" if unit else name


def _output_label(result, name, units) -> tuple[str, str | None]:
    """Label and unit of a sweep's output: jaxrail's speed functions are known, ``units[output name]`` overrides."""
    label, unit = _SPEED_LABELS.get(result.meta.get("function"), ("critical speed", None))
    out = name or next(iter(result.data))
    if units and out in units:
        unit = units[out]
    return label, unit


def _with_unit(x: float, unit: str | None, fmt: str = "g") -> str:
    return f"{x:{fmt}}" if unit in (None, "-") else f"{x:{fmt}} {unit}"


def _log_ticks(axis):
    """A log axis labelled at the decades, and also at ``2, 5 x 10^k`` where it spans one to three decades and at
    ``2, 3, 5, 7 x 10^k`` where it spans less than one: matplotlib's default labels every minor tick of a short log
    axis (2, 3, ... 9 x 10^k), and they run into each other."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    lo, hi = sorted(axis.get_view_interval())
    if not (lo > 0 and hi > lo):
        return
    decades = np.log10(hi / lo)
    subs = (2.0, 3.0, 5.0, 7.0) if decades < 1 else (2.0, 5.0) if decades < 3 else ()
    axis.set_minor_locator(LogLocator(base=10.0, subs=tuple(np.arange(2, 10, dtype=float))))
    if not subs:
        axis.set_minor_formatter(NullFormatter())
        return

    def label(x, _pos):
        k = int(np.floor(np.log10(x) + 1e-9))
        mant = x / 10.0**k
        near = [s for s in subs if abs(mant - s) < 1e-6 * s]
        return rf"${near[0]:g}\times10^{{{k}}}$" if near else ""

    axis.set_minor_formatter(FuncFormatter(label))


def _figure(ax, ncols=1, width=6.4, nrows=1, height=4.2, sharex=False):
    if ax is not None:
        return ax.figure, [ax] if ncols * nrows == 1 else list(np.ravel(ax))
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=sharex)
    return fig, list(np.ravel(np.atleast_1d(axes)))


def mode_branches(p, speeds):
    """Eigenvalues of the lateral model (54,23b) against speed, sorted into continuous branches with mode labels.

    Branches are followed from one speed to the next by the assignment that minimises the total eigenvalue jump
    (``scipy.optimize.linear_sum_assignment``); each branch is labelled by the coordinate that dominates its
    eigenvector (``v``, ``phi`` or ``psi``, in the units of (54,23b)) over the speeds, and the branch that crosses
    into the right half-plane is labelled ``hunting``.

    Args:
        p: a :class:`~jaxrail.LinearLateral` (dimensionless speeds and eigenvalues) or a
            :class:`~jaxrail.Vehicle` (speeds in m/s, eigenvalues in 1/s: ``lambda W / ell``).
        speeds: 1-D increasing speeds (> 0).

    Returns:
        ``(lam, labels)``: complex array ``(len(speeds), 6)`` with column ``k`` one branch, and six labels.
    """
    import jax
    import jax.numpy as jnp
    from scipy.optimize import linear_sum_assignment

    from .models.dimensionless import dimensionless
    from .models.linear import LinearLateral, lateral_state_matrix
    from .vehicle import Vehicle

    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or np.any(speeds <= 0):
        raise ValueError("mode_branches: speeds must be a 1-D array of positive speeds.")
    if isinstance(p, Vehicle):
        g = dimensionless(p)
        lat, W, ell = g.lateral, float(g.W), float(g.ell)
        V = speeds / W
        scale = W / ell
    elif isinstance(p, LinearLateral):
        lat, V, scale = p, speeds, 1.0
    else:
        raise ValueError(f"mode_branches: expected a LinearLateral or a Vehicle, got {type(p).__name__}.")
    J = jax.vmap(lambda v: lateral_state_matrix(lat, v))(jnp.asarray(V))
    w, vec = np.linalg.eig(np.asarray(J))
    lam = np.empty_like(w)
    amp = np.empty((len(V), 6, 3))
    order = np.arange(6)
    for i in range(len(V)):
        if i:
            cost = np.abs(lam[i - 1][:, None] - w[i][None, :])
            _, order = linear_sum_assignment(cost)
        else:
            order = np.argsort(w[0].imag)
        lam[i] = w[i][order]
        q = np.abs(vec[i][:3, order]).T
        amp[i] = q / np.maximum(q.sum(axis=1, keepdims=True), 1e-300)
    labels = [_COORDS[int(np.argmax(amp[:, k].mean(axis=0)))] for k in range(6)]
    crosses = [bool(np.any(lam[:, k].real > 0) and np.any(lam[:, k].real < 0)) for k in range(6)]
    for k in range(6):
        if crosses[k] and abs(lam[:, k].imag).max() > 0:
            labels[k] = "hunting (" + labels[k] + ")"
    return lam * scale, labels


def root_locus(p, speeds, *, ax=None) -> Figure:
    """Root locus of the lateral model: the eigenvalues in the complex plane as the speed rises (left) and their
    real parts against speed (right), branches labelled by mode; the linear critical speed is marked.

    Each complex pair is drawn once (upper half-plane). The view frames the oscillatory modes; the legend names
    the modes that can be seen in it (a creep-damped real mode far to the left is drawn but not listed).

    Args:
        p: :class:`~jaxrail.LinearLateral` (dimensionless: speed in units of ``W``, eigenvalues of ``W/ell``) or
            :class:`~jaxrail.Vehicle` (speed in m/s, eigenvalues in 1/s).
        speeds: 1-D increasing positive speeds.
        ax: optional pair of Axes to draw into.

    Example:
        >>> fig = jr.plot.root_locus(jr.examples.two_axle(), np.linspace(1, 120, 300))
        >>> fig.savefig("root_locus.png")
    """
    from .analysis.critical_speed import critical_speed, critical_speed_physical
    from .vehicle import Vehicle

    physical = isinstance(p, Vehicle)
    speeds = np.asarray(speeds, dtype=float)
    lam, labels = mode_branches(p, speeds)
    fig, (a1, a2) = _figure(ax, ncols=2, width=11)
    speed_label = "speed V [m/s]" if physical else "speed V [W]"
    re_label, im_label = ("Re λ [1/s]", "Im λ [1/s]") if physical else ("Re λ [W/ℓ]", "Im λ [W/ℓ]")
    colors = {}
    palette = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    norm = Normalize(speeds.min(), speeds.max())
    # the creep-damped real modes go to -inf as 1/V at low speed: frame the oscillatory modes instead
    scale = float(np.max(np.abs(lam.imag))) or float(np.max(np.abs(lam.real)))
    lo, hi = -0.6 * scale, 0.15 * scale
    listed = set()
    sc = None
    for k in range(6):
        if lam[:, k].imag.mean() < 0:  # draw each complex pair once (upper half-plane)
            continue
        lab = labels[k]
        c = colors.setdefault(lab, palette[len(colors) % len(palette)])
        in_view = bool(np.any((lam[:, k].real >= lo) & (lam[:, k].real <= hi)))
        legend = lab if in_view and lab not in listed else None
        if legend:
            listed.add(lab)
        a1.plot(lam[:, k].real, lam[:, k].imag, "-", color=c, lw=1.2, label=legend)
        sc = a1.scatter(lam[:, k].real, lam[:, k].imag, c=speeds, cmap="viridis", norm=norm, s=4, zorder=3)
        a2.plot(speeds, lam[:, k].real, "-", color=c, lw=1.4, label=legend)
    a1.set_xlim(lo, hi)
    a2.set_ylim(lo, hi)
    a1.axvline(0, color="k", lw=0.8)
    a1.set_xlabel(re_label)
    a1.set_ylabel(im_label)
    a1.set_title("root locus (colour: speed)")
    if sc is not None:
        fig.colorbar(sc, ax=a1, label=speed_label)
    a2.axhline(0, color="k", lw=0.8)
    Vc = float(critical_speed_physical(p) if physical else critical_speed(p))
    if np.isfinite(Vc) and speeds.min() <= Vc <= speeds.max():
        a2.axvline(Vc, color="tab:red", ls="--", lw=1)
        a2.annotate(f"V_c = {Vc:.4g}" + (" m/s" if physical else " W"), (Vc, 0), xytext=(6, -14),
                    textcoords="offset points", color="tab:red")
    a2.set_xlabel(speed_label)
    a2.set_ylabel(re_label)
    a2.set_title("damping of each mode against speed")
    for a in (a1, a2):
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8, loc="best")
    return fig


def stability_map(result, *, speed=None, ax=None, name=None, log=False, units=None) -> Figure:
    """Stability map: the critical speed over two parameters (a grid :class:`~jaxrail.SweepResult`).

    Colour is the critical speed, capped at the 95th percentile so that a few huge crossings do not wash it out
    (the colour bar then says so and where); black contour lines label it. Points unstable at vanishing speed
    (``V_c = 0``) are dark grey, points stable at every speed (``inf``) white with a hatch, failed points (NaN or
    a failed status) red (crosses when few). With ``speed`` the contour ``V_c = speed`` is drawn thick white and
    the region hunting at that operating speed is cross-hatched. The legend lists only what the map shows.

    Axis and colour-bar units are those of jaxrail's names (Vehicle fields and derived names in SI, the
    dimensionless groups ``[-]``; the output of :func:`~jaxrail.critical_speed_physical` in m/s, of
    :func:`~jaxrail.critical_speed` in units of ``W``); ``units={"name": "unit"}`` gives or overrides the unit of an
    axis or of the output (``"value"``, or the output ``name``).

    Example:
        >>> res = jr.sweep(jr.critical_speed, p, {"C": np.linspace(0.05, 2, 200), "A": np.linspace(0, 1, 200)})
        >>> jr.plot.stability_map(res, speed=0.8).savefig("map.png")
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if len(result.axes) != 2 or not result.grid:
        raise ValueError("stability_map: needs a grid sweep over exactly two axes.")
    (nx, x), (ny, y) = result.axes.items()
    if name is None and len(result.data) > 1:
        name = "speed"
    Z = np.asarray(result[name] if name else result.values, dtype=float)
    ok = np.asarray(result.ok)
    label, unit = _output_label(result, name, units)
    fig, (a,) = _figure(ax, width=7)
    finite = np.isfinite(Z) & ok & (Z > 0)
    zmax = float(np.percentile(Z[finite], 95)) if finite.any() else 1.0
    capped = bool(finite.any() and Z[finite].max() > zmax)
    Zc = np.where(finite, np.minimum(Z, zmax), np.nan)
    X, Y = np.meshgrid(x, y, indexing="ij")
    m = a.pcolormesh(X, Y, Zc, cmap="viridis", shading="auto", vmin=0, vmax=zmax)
    cap = f" (capped at {_with_unit(zmax, unit, '.3g')})" if capped else ""
    fig.colorbar(m, ax=a, label=_labelled(label, unit) + cap, extend="max" if capped else "neither")
    if finite.sum() > 3:
        cs = a.contour(X, Y, Zc, levels=8, colors="k", linewidths=0.6)
        a.clabel(cs, fontsize=7, fmt="%.3g")
    handles = []
    zero = ok & (Z == 0)
    if zero.any():
        a.contourf(X, Y, zero.astype(float), levels=[0.5, 1.5], colors=["0.25"])
        handles.append(Patch(color="0.25", label="unstable at any speed (V_c = 0)"))
    inf = ok & np.isposinf(Z)
    if inf.any():
        a.contourf(X, Y, inf.astype(float), levels=[0.5, 1.5], colors=["white"], hatches=["//"])
        handles.append(Patch(facecolor="white", edgecolor="k", hatch="//", label="stable at every speed"))
    bad = ~ok
    if bad.any():
        if bad.sum() <= 200:
            handles += a.plot(X[bad], Y[bad], "x", color="tab:red", ms=3, label=f"failed ({int(bad.sum())})")
        else:
            a.contourf(X, Y, bad.astype(float), levels=[0.5, 1.5], colors=["tab:red"])
            handles.append(Patch(color="tab:red", label=f"failed / outside the model ({int(bad.sum())} points)"))
    if speed is not None:
        at = _with_unit(float(speed), unit)
        hunting = ok & ~(Z > speed)
        if hunting.any():
            a.contourf(X, Y, hunting.astype(float), levels=[0.5, 1.5], colors="none", hatches=["xx"])
            handles.append(Patch(fill=False, hatch="xx", label=f"hunting at V = {at} (hatched)"))
        bound = a.contour(X, Y, np.where(ok & ~np.isnan(Z), np.minimum(Z, 10 * abs(speed) + 1), np.nan),
                          levels=[speed], colors="white", linewidths=2.5)
        if any(len(seg) for seg in bound.allsegs[0]):
            handles.append(Line2D([], [], color="white", lw=2.5, label=f"boundary of stability at V = {at}"))
    a.set_xlabel(_labelled(nx, _unit(nx, units)))
    a.set_ylabel(_labelled(ny, _unit(ny, units)))
    if log:
        a.set_xscale("log")
        a.set_yscale("log")
        _log_ticks(a.xaxis)
        _log_ticks(a.yaxis)
    a.set_title("linear critical speed")
    if handles:
        a.legend(handles=handles, fontsize=8, loc="upper right", framealpha=0.8)
    return fig


def critical_speed_curve(result, *, ax=None, name=None, label=None, units=None) -> Figure:
    """Critical speed against one parameter (a 1-axis :class:`~jaxrail.SweepResult`); designs stable at every
    speed marked at the top, failed points at zero. Units as in :func:`stability_map`; ``label`` names the curve
    in a legend.

    Example:
        >>> res = jr.sweep(jr.critical_speed_physical, veh, {"rho0_wheel": np.linspace(0.35, 1.0, 100)})
        >>> jr.plot.critical_speed_curve(res).savefig("curve.png")
    """
    if len(result.axes) != 1:
        raise ValueError("critical_speed_curve: needs a sweep over exactly one axis.")
    (nx, x), = result.axes.items()
    x = np.asarray(x)
    if name is None and len(result.data) > 1:
        name = "speed"
    Z = np.asarray(result[name] if name else result.values, dtype=float)
    ok = np.asarray(result.ok)
    ylabel, unit = _output_label(result, name, units)
    fig, (a,) = _figure(ax)
    good = ok & np.isfinite(Z)
    a.plot(x, np.where(good, Z, np.nan), "-", lw=1.6, label=label if good.any() else None)
    inf = ok & np.isposinf(Z)
    if inf.any():
        a.plot(x[inf], np.full(inf.sum(), a.get_ylim()[1]), "^", color="tab:green", label="stable at every speed")
    if (~ok).any():
        a.plot(x[~ok], np.zeros((~ok).sum()), "x", color="tab:red", label=f"failed ({int((~ok).sum())})")
    a.set_xlabel(_labelled(nx, _unit(nx, units)))
    a.set_ylabel(_labelled(ylabel, unit))
    a.grid(alpha=0.3)
    if a.get_legend_handles_labels()[0]:
        a.legend(fontsize=8)
    return fig


_GROUPS = ("C", "A", "Gamma", "m_psi", "m_phi", "m_vphi", "k_phi")


def tune_history(history, *, ax=None, unit=None) -> Figure:
    """Design history of :func:`jaxrail.tune` or :func:`jaxrail.maximize_critical_speed`.

    Left: the critical speed against the optimizer step, with the target (a tuning only) and the start of the
    Gauss-Newton polish when there was one. Right: for a tuning, the relative miss ``|V_c/target - 1|``; for a
    maximisation (no target), the free quantities relative to their start.

    ``unit``: of the critical speed; by default ``W`` (dimensionless) when every free quantity is a group of
    :class:`~jaxrail.LinearLateral`, else ``m/s``.
    """
    fig, (a1, a2) = _figure(ax, ncols=2, width=10)
    speed = np.asarray(history.speed, dtype=float)
    steps = np.arange(len(speed))
    target = float(history.target)
    if unit is None:
        unit = "W" if all(n in _GROUPS for n in history.params) else "m/s"
    vlabel = f"critical speed V_c [{unit}]"
    a1.plot(steps, speed, "-", label="critical speed")
    if np.isfinite(target):
        a1.axhline(target, color="tab:red", ls="--", label=f"target {_with_unit(target, unit)}")
    if int(history.polish_from) >= 0:
        a1.axvline(int(history.polish_from), color="0.4", ls=":", lw=1, label="Gauss-Newton polish from here")
    a1.set_xlabel("optimizer step")
    a1.set_ylabel(vlabel)
    if np.isfinite(target):
        a1.set_title("tuning toward the target")
    else:
        smallest = str(history.message).startswith("smallest")
        a1.set_title(f"search for the {'smallest' if smallest else 'largest'} critical speed")
    if len(a1.get_legend_handles_labels()[0]) > 1:
        a1.legend(fontsize=8)
    if np.isfinite(target):
        a2.semilogy(steps, np.maximum(np.abs(speed / target - 1), 1e-17), "-")
        a2.set_ylabel("|V_c / target - 1| [-]")
        a2.set_title("relative miss of the target")
    else:
        for n, v in history.params.items():
            v = np.asarray(v, dtype=float).reshape(len(speed), -1)
            for i in range(v.shape[1]):
                tag = n if v.shape[1] == 1 else f"{n}[{i}]"
                v0 = v[0, i]
                if v0 != 0:
                    a2.plot(steps, v[:, i] / v0, "-", label=tag)
                else:  # a quantity starting at zero: 1 + its change, so that it shares the axis
                    a2.plot(steps, 1.0 + v[:, i], "-", label=f"1 + {tag}")
        a2.set_ylabel("free quantity / its start value [-]")
        a2.set_title("free quantities")
        if a2.get_legend_handles_labels()[0]:
            a2.legend(fontsize=8)
    a2.set_xlabel("optimizer step")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    return fig


def _pick(index):
    return (lambda x: np.asarray(x)) if index is None else (lambda x: np.asarray(x)[index])


def time_history(sim, index: int | None = None, title: str | None = None) -> Figure:
    """Wheelset lateral shifts [mm], frame yaw [mrad] and body lateral acceleration [m/s^2] against time [s].

    ``sim``: a :class:`jaxrail.Simulation` (one run, or an ensemble with ``index`` picking a run).

    Example:
        >>> jr.plot.time_history(jr.simulate(model, 80.0, 10.0, 0.003)).savefig("run.png")
    """
    pick = _pick(index)
    ts, y, st, acc = pick(sim.ts), pick(sim.y), pick(sim.states), pick(sim.lateral_acceleration)
    fig, ax = _figure(None, nrows=3, width=8, height=6.5, sharex=True)
    for i in range(y.shape[-1]):
        ax[0].plot(ts, 1e3 * y[:, i], label=f"wheelset {i + 1}")
    ax[0].set(ylabel="y (left +) [mm]")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(ts, 1e3 * st[:, 2])
    ax[1].set(ylabel="frame yaw psi [mrad]")
    ax[2].plot(ts, acc)
    ax[2].set(ylabel="body lat. acc. [m/s^2]", xlabel="time [s]")
    v = pick(sim.speed)
    fig.suptitle(title or f"V = {v[0]:.1f} m/s" + (f" -> {v[-1]:.1f} m/s" if abs(v[-1] - v[0]) > 1e-9 else ""))
    return fig


def bifurcation(diagram, linear_speed: float | None = None, title: str | None = None, ax=None,
                model_linear_speed: float | None = None) -> Figure:
    """Limit-cycle amplitude [mm] against speed [m/s] from both initial offsets
    (:func:`jaxrail.bifurcation_diagram`), with the nonlinear ``V_nl``, the linear core's ``V_c`` (54,23b) and,
    if given, the crossing of the first-order model's own linearization marked."""
    fig, (a,) = _figure(ax, width=7, height=4)
    V = np.asarray(diagram.speeds)
    for amp, y0, style in ((diagram.amplitude_large, diagram.y0_large, dict(fmt="o-")),
                           (diagram.amplitude_small, diagram.y0_small, dict(fmt="s--", ms=4))):
        amp = 1e3 * np.asarray(amp, dtype=float)
        fmt = style.pop("fmt")
        a.plot(V, amp, fmt, label=f"from y0 = {1e3 * float(y0):.1f} mm" if np.isfinite(amp).any() else None, **style)
    rest = diagram.at_rest_off_centre(True) | diagram.at_rest_off_centre(False)
    if rest.any():
        a.plot(V[rest], np.zeros(rest.sum()), "v", color="tab:purple", ms=7,
               label=f"at rest off-centre, no cycle ({int(rest.sum())})")
    failed = ~np.isfinite(np.asarray(diagram.amplitude_large, dtype=float))
    if failed.any():
        a.plot(V[failed], np.zeros(failed.sum()), "x", color="tab:red",
               label=f"run without amplitude ({int(failed.sum())})")
    for value, style, text in (
        (diagram.critical_speed, dict(color="C3", lw=1), "nonlinear V_nl ~ {:.1f} m/s"),
        (linear_speed, dict(color="k", ls=":", lw=1), "linear V_c (54,23b) = {:.1f} m/s"),
        (model_linear_speed, dict(color="0.4", ls="--", lw=1), "model linearized V_c = {:.1f} m/s"),
    ):
        if value is not None and np.isfinite(float(value)):
            a.axvline(float(value), label=text.format(float(value)), **style)
    a.set(xlabel="speed [m/s]", ylabel="limit-cycle amplitude [mm]", title=title or "bifurcation diagram")
    if a.get_legend_handles_labels()[0]:
        a.legend(fontsize=8)
    return fig


def limit_cycles(branch, *, wheelset: int = 0, critical=None, title: str | None = None, ax=None) -> Figure:
    """Limit-cycle amplitude [mm] of one wheelset against speed [m/s] along a branch of :func:`jaxrail.limit_cycles`:
    stable cycles solid, unstable dashed, folds and period doublings marked, from the Hopf point (amplitude 0) or
    from the given cycle of a branch started there (``cycle=``);
    ``critical`` (a :class:`jaxrail.NonlinearCriticalSpeed`) marks its fold cycle, ``V_nl``."""
    fig, (a,) = _figure(ax, width=7, height=4)
    n = int(branch.n_points)
    hopf = np.isfinite(float(branch.hopf_speed))  # NaN for a branch started from a given cycle
    V = np.concatenate([[float(branch.hopf_speed)] if hopf else [], np.asarray(branch.speed)[:n]])
    amp = np.concatenate([[0.0] if hopf else [], 1e3 * np.asarray(branch.amplitude)[:n, wheelset]])
    stable = np.concatenate([[False] if hopf else [], np.asarray(branch.stable)[:n]]).astype(bool)
    first = 1 if hopf else 0
    for flag, style, text in ((True, dict(color="C0", lw=2), "stable cycles"),
                              (False, dict(color="C3", ls="--", lw=1.5), "unstable cycles")):
        # one segment per run of equal stability, each joined to the next point so that the line is continuous
        y = np.where(np.r_[stable[1:] == flag, False] | (stable == flag), amp, np.nan)
        if np.isfinite(y).any():
            a.plot(V, y, label=text, **style)
    if hopf:
        a.plot(V[:1], amp[:1], "ko", ms=5, label=f"Hopf point {V[0]:.1f} m/s")
    elif n:
        a.plot(V[:1], amp[:1], "ks", ms=5, mfc="none", label=f"start {V[0]:.1f} m/s")
    for mask, marker, text in ((np.asarray(branch.fold)[:n], "D", "fold"),
                               (np.asarray(branch.period_doubling)[:n], "^", "period doubling")):
        if mask.any():
            a.plot(V[first:][mask], amp[first:][mask], marker, color="k", ms=6, mfc="none", label=text)
    if critical is not None and bool(np.asarray(critical.fold)):
        a.plot([float(critical.speed)], [1e3 * float(np.asarray(critical.amplitude)[wheelset])], "*", color="C2",
               ms=12, label=f"V_nl = {float(critical.speed):.2f} m/s")
    a.set(xlabel="speed [m/s]", ylabel=f"amplitude, wheelset {wheelset + 1} [mm]",
          title=title or "limit cycles by continuation")
    a.legend(fontsize=8)
    return fig


def wheel_forces(model, sim, index: int | None = None) -> Figure:
    """Lateral ``Y`` and vertical ``Q`` wheel forces [kN] (51,2b) and ``Y/Q`` per axle along a run, with the
    Nadal limit 0.8."""
    import jax
    import jax.numpy as jnp

    pick = _pick(index)
    ts, st, sp = pick(sim.ts), pick(sim.states), pick(sim.speed)
    ok = np.all(np.isfinite(st), axis=-1)
    ts, st, sp = ts[ok], st[ok], sp[ok]
    acc = (sp[-1] - sp[0]) / (ts[-1] - ts[0]) if ts.size > 1 else 0.0
    diag = jax.vmap(lambda t, x: model.diagnostics(t, x, (jnp.asarray(sp[0]), jnp.asarray(acc))))(
        jnp.asarray(ts), jnp.asarray(st))
    Y, Q, YQ = np.asarray(diag.Y), np.asarray(diag.Q), np.asarray(diag.YQ)
    fig, ax = _figure(None, nrows=3, width=8, height=6.5, sharex=True)
    for i in range(Y.shape[1]):
        for j, side in enumerate(("right", "left")):
            ax[0].plot(ts, 1e-3 * Y[:, i, j], label=f"axle {i + 1} {side}")
            ax[1].plot(ts, 1e-3 * Q[:, i, j])
        ax[2].plot(ts, YQ[:, i], label=f"axle {i + 1}")
    ax[2].axhline(0.8, color="k", ls=":", lw=1, label="Nadal limit Y/Q = 0.8")
    ax[0].set(ylabel="lateral force Y [kN]")
    ax[1].set(ylabel="vertical force Q [kN]")
    ax[2].set(ylabel="Y/Q (flanging side) [-]", xlabel="time [s]")
    ax[0].legend(fontsize=7, ncol=2)
    ax[2].legend(fontsize=7)
    return fig
