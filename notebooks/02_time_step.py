# %% [markdown]
# # 02 The time step (paper Fig. 8-9 and Table 4)
#
# **Question.** Which time step `dt` does the fourth-order Runge-Kutta (RK4) integration of the
# coupled train-track-bridge system need? The paper states that `dt = 1e-2 s` is sufficient
# and that smaller steps leave the results unchanged; its Table 4 of time steps is missing
# from our copy.
#
# **Model variant.** The paper's reference case with track (TTBIS): one car on the 50 m bridge,
# at 50 km/h (Fig. 8) and 300 km/h (Fig. 9), 10 s of analysis, with the seeded random
# irregularity. We look at the car-body bounce displacement and acceleration and the right
# bridge midpoint, for several `dt`; at RK4's stability limit; and at the paper's `1e-2 s`.

# %%
# %matplotlib inline
import warnings

import numpy as np
import pandas as pd

import ttbis_core as tt
from ttbis_core import figures, notebook, plotting, report, studies, widgets

session = notebook.setup()

# %%
sc = tt.load_case("paper")
plotting.parameter_table(
    sc,
    [
        "speed",
        "duration",
        "dt",
        "method",
        "output_every",
        "with_track",
        "track.",
        "contact.",
        "irregularity.seed",
    ],
)

# %% [markdown]
# ## RK4's stability limit
#
# RK4 is only conditionally stable: `dt` times every eigenvalue of the system must lie in its
# stability region, so the largest stable `dt` is set by the **highest** eigenfrequency of the
# linearised system (over the positions the train takes). `ttbis` computes it before a run
# and refuses a larger `dt`. The variants below show what sets it.

# %%
stiff = {
    "TTBIS (reference case)": {},
    "TBI (no track)": {"with_track": False},
    "TTBIS, pads 0.1 k_p": {"track.kp": 0.1 * sc.track.kp},
    "TTBIS, pads 10 k_p": {"track.kp": 10 * sc.track.kp},
    "TTBIS, contact 1.2e8 N/m": {"contact.stiffness": 1.2e8},
    "TBI, contact 1.2e8 N/m": {"with_track": False, "contact.stiffness": 1.2e8},
}
limits = studies.stability_table({name: tt.load_case("paper", ov) for name, ov in stiff.items()})
limits

# %% [markdown]
# With this track the limit is about `1e-3 s`. It is set by the track itself (a half sleeper
# between a stiff pad and the ballast, coupled to the rail and the wheels, vibrates at a few
# hundred hertz) and, without track, by the wheels on the linearised Hertz contact (about
# 1.2e9 N/m). To be stable at `1e-2 s`, RK4 needs every mode of the model below about 44 Hz:
# none of the variants above gets there, not even a contact ten times softer without track. So at
# `dt = 1e-2 s` the paper cannot have integrated this model with classical RK4: it must have
# used a much softer contact and track, or another (implicit) scheme. This is what `ttbis`
# says when asked:

# %%
try:
    tt.simulate(tt.load_case("paper", {"dt": 1e-2}))
except tt.UnstableTimeStepError as err:
    print(f"{type(err).__name__}: {err}")

# %% [markdown]
# ## Time histories for several `dt` (paper's Fig. 8 and 9)
#
# Histories stored every millisecond (or every step for the coarser steps); the last `dt` is
# the stability limit itself.

# %%
columns = ["car0.bounce", "car0.bounce.acc", "bridge.right.mid"]
limit = limits.loc["TTBIS (reference case)", "RK4 limit (s)"]
dts = [1e-4, 2.5e-4, 5e-4, 9e-4, limit]


def at(speed, dt, **more):
    every = max(1, round(1e-3 / dt))
    return studies.cached_simulate(
        tt.load_case("paper", {"speed": speed, "dt": dt, "output_every": every, **more})
    )


slow, fast = 50 / 3.6, sc.speed
names = {dt: f"dt = {dt:.3g} s" + (" (RK4 limit)" if dt == limit else "") for dt in dts}
runs_slow = {names[dt]: at(slow, dt) for dt in dts}
fig = plotting.histories(runs_slow, columns, title="50 km/h: the curves of all time steps coincide")
figures.save_figure(fig, "fig08_time_step_50kmh")

# %%
runs_fast = {names[dt]: at(fast, dt) for dt in dts}
fig = plotting.histories(
    runs_fast,
    columns,
    tmax=3.0,
    title="300 km/h: the curves of all time steps coincide",
    marks={"last axle leaves": plotting.crossing_time(sc)},
)
figures.save_figure(fig, "fig09_time_step_300kmh")

# %% [markdown]
# **About the warning.** When a wheel leaves the bridge it meets the end of the simply
# supported rail at `x = L`, where the rail's slope jumps (the approaches are rigid). The
# linear wheel-rail spring then goes briefly tensile: a real wheel would lift off for an
# instant, which the linear contact does not represent. This dominates the peaks of the
# contact forces (which these studies do not use); the car body, behind two suspension
# stages, and the bridge beams hardly feel it. We have seen the warning once; the cell
# below silences it for the rest of the notebook.

# %%
warnings.filterwarnings("ignore", category=tt.ContactLossWarning)

# %% [markdown]
# ## Our Table 4: time step, run time and error
#
# Errors against a run at `dt = 2.5e-5 s` (four times finer than the finest below), as the
# largest difference of the history from the reference's (`error`) and the difference of the
# peaks over every step (`peak error`), both as a fraction of the reference peak. The run times
# are those of this machine and vary from run to run (the first Newmark run includes compiling
# it). The last rows use the Newmark (average acceleration) scheme, which is unconditionally
# stable, at `5e-3 s` and at the paper's `1e-2 s`.

# %%
reference_runs = {speed: at(speed, 2.5e-5, output_every=4) for speed in (slow, fast)}
tables = {}
for name, speed, runs in (("50 km/h", slow, runs_slow), ("300 km/h", fast, runs_fast)):
    newmark = {f"newmark dt = {dt:.3g} s": at(speed, dt, method="newmark") for dt in (5e-3, 1e-2)}
    tables[name] = plotting.run_table({**runs, **newmark}, reference_runs[speed], columns)
table4 = pd.concat(tables)
table4.style.format(
    {
        "dt_s": "{:.3g}",
        "run_time_s": "{:.2f}",
        **{c: "{:.1e}" for c in table4.columns if "error" in c},
    }
)

# %% [markdown]
# ## Convergence order
#
# For time steps that divide 1 ms the histories are compared at the same instants, so the
# error is the integrator's alone. RK4 is fourth-order: halving `dt` divides the error by 16.
# Every output shows it, down to errors a billion times smaller than the displacements; the
# car-body acceleration is the output that needs the finest step.

# %%
conv_dts = np.array([5e-4, 2.5e-4, 2e-4, 1.25e-4, 1e-4])
errors = {}
for name, speed in (("50 km/h", slow), ("300 km/h", fast)):
    dev = {dt: plotting.deviation(at(speed, dt), reference_runs[speed], columns) for dt in conv_dts}
    for c in columns:
        errors[f"{reference_runs[speed].output(c).label}, {name}"] = np.array(
            [dev[dt].loc[c, "relative_error"] for dt in conv_dts]
        )
orders = pd.Series(
    {name: plotting.fit_order(conv_dts, e) for name, e in errors.items()}, name="fitted order"
)
assert (orders > 3.5).all(), orders
orders.to_frame()

# %%
fig = plotting.convergence(
    conv_dts, errors, title="RK4 error against the time step (reference dt = 2.5e-5 s)"
)
figures.save_figure(fig, "fig09b_convergence")

# %% [markdown]
# ## What the paper's `1e-2 s` gives with an implicit scheme
#
# The same passage with Newmark's average-acceleration scheme at `1e-2 s` against RK4 at
# `1e-4 s`. The curves nearly coincide: the displacements are within about 1 % of their peaks
# and the car-body acceleration within a few per cent (Table 4 above). The car body and the
# bridge respond at a few hertz, which a step of `1e-2 s` resolves; the stiff track and contact
# modes that limit RK4 carry little of these outputs. So the paper's statement holds for an
# implicit scheme, not for the RK4 it names.

# %%
fig = plotting.histories(
    {
        "RK4, dt = 1e-4 s": runs_fast["dt = 0.0001 s"],
        "Newmark, dt = 1e-2 s": at(fast, 1e-2, method="newmark"),
    },
    columns,
    tmax=3.0,
    title="300 km/h",
)
figures.save_figure(fig, "fig09d_newmark_1e-2")

# %% [markdown]
# ## Try it: time step and speed
#
# The panel runs the reference case at the slider's `dt` and speed (m/s) and draws it against
# the same passage at `dt = 1e-4 s`; the largest difference relative to the peak is printed in
# each panel. The `dt` slider stops just below the stability limit.

# %%
panel = widgets.Panel(
    "paper",
    [
        widgets.slider("dt", sc.dt, 1e-4, 9e-4, 5e-5, description="dt (s)", fmt=".2e"),
        widgets.slider("speed", sc.speed, 5.0, 150.0, 1.0, description="speed (m/s)"),
    ],
    compute=lambda sc: studies.time_step_pair(sc, reference_dt=1e-4),
    draw=lambda runs: plotting.time_step_comparison(runs, columns, window=plotting.passage_window),
    peaks=columns,
)
panel

# %% [markdown]
# The same plot, without a kernel, at `dt = 9e-4 s`, just below the limit, at 300 km/h:

# %%
near = {"dt": 9e-4, "speed": sc.speed}
runs = studies.time_step_pair(tt.load_case("paper", near), reference_dt=1e-4)
fig = plotting.time_step_comparison(runs, columns, window=plotting.passage_window)
figures.save_figure(fig, "fig09c_rk4_near_limit")

# %% [markdown]
# ## Paper vs ours
#
# The paper's only number for this study is its time step, and the time the car needs to get
# all its wheelsets onto the bridge at 300 km/h.

# %%
car = sc.vehicle.car
d = 2 * (car.bogie_semi_spacing + car.axle_semi_spacing)
table = report.compare(
    [
        (
            "sufficient time step, TTBIS (ours: RK4 limit)",
            1e-2,
            limits.loc["TTBIS (reference case)", "RK4 limit (s)"],
            "s",
            "RK4 unstable above it: stiff pads and track",
        ),
        (
            "sufficient time step, TBI (ours: RK4 limit)",
            1e-2,
            limits.loc["TBI (no track)", "RK4 limit (s)"],
            "s",
            "RK4 unstable above it: Hertz contact",
        ),
        ("all wheelsets on the bridge, d / v at 300 km/h", 0.24, d / sc.speed, "s", ""),
    ]
)
table["difference_%"] = table["difference_%"].round(6) + 0.0  # no rounding noise in the table
notebook.table(table)

# %% [markdown]
# ## What we learned
#
# - With this track and contact, classical RK4 is stable only up to about `1e-3 s` (with
#   track) and `2.5e-3 s` (without); the paper's `1e-2 s` is beyond both, so the paper must
#   have used a softer contact and track or a different scheme than the one it names. We say
#   so rather than soften the model to make `1e-2 s` work.
# - Below the limit the results do not depend on `dt` for practical purposes: the curves of
#   Fig. 8 and 9 coincide, and even at the limit the car-body acceleration is within a few
#   tenths of a per cent. The error falls with the fourth power of `dt`, as RK4 should.
# - The reference case's time step, `2.5e-4 s` (in the parameter table), is about a quarter of
#   the limit: not for the car body and the bridge, which are converged at twice that step, but
#   for the stiff channels (contact forces, wheelset and rail accelerations), which ring after
#   each bridge end and need it to be within 0.5 % of their peaks (at `5e-4 s` they were off by
#   3-7 %). The run estimates the step its least resolved mode needs and warns when `dt` is
#   coarser (`tt.AccuracyWarning`, `result.info["converged"]`).
# - An unconditionally stable scheme (Newmark) at the paper's `1e-2 s` gets the car-body and
#   bridge histories within about 1 % (displacements) and a few per cent (car-body
#   acceleration): for these outputs `1e-2 s` is indeed sufficient, with such a scheme.
# - The results depend on the seeded irregularity only through the excitation; the
#   conclusions about `dt` do not.
