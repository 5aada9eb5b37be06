# %% [markdown]
# # 04 Speed sweep: peak responses from 2 to 150 m/s (paper Fig. 14-16)
#
# **Question.** How do the largest responses of the car body and of the bridge beams change
# with the speed of the car, with and without the track, and do they peak at the critical
# speeds of the paper's Table 5?
#
# **Resolution, as in the paper.** Speeds from 2 to 150 m/s in steps of 1 m/s (149 speeds),
# both models: 298 passages of 10 s (the paper's analysis time) of the reference case
# (`data/paper.toml`: one car, 50 m bridge). A point of a curve is the largest absolute value
# of that output over every time step of its passage. Below about 7 m/s the car does not get
# across the bridge within the 10 s (at 2 m/s it covers 20 m), as in the paper's setting.

# %% [markdown]
# **Model variants.** TBI (*train-bridge interaction*, `with_track = False`): the rail is
# fixed to the bridge beam. TTBIS (*train-track-bridge interaction system*,
# `with_track = True`): each rail lies on pads, sleepers and ballast on its own bridge beam.
# The car is the 31-DOF car of `data/train.toml`; the bridge is two simply supported beams,
# one under each rail (`data/bridge.toml`); a random vertical irregularity (seed 1) excites
# both rails.

# %%
# %matplotlib inline
import ttbis_core as tt
from ttbis_core import figures, modes, notebook, plotting, studies, widgets

session = notebook.setup()

# %% [markdown]
# The parameters that matter here, read from `data/` by `studies.parameters`:

# %%
studies.parameters({"speed": 300 / 3.6})

# %% [markdown]
# The speed in the table is the reference speed (300 km/h); here it is swept.
#
# ## Critical speeds (Table 5)
#
# Eq. 20: $v_{cr,j} = d\, f_j / i$ with $d$ = 20 m from the first to the last axle and one
# half cycle ($i = 1$); $f_j$ from Eq. 19 for the bare girders. The girders are reconstructed
# from Table 5's frequencies, so this reproduces Table 5 by construction. The speeds below
# 150 m/s are marked in the figures.

# %%
sc = tt.load_case("paper")
marks = studies.critical_speeds(sc, vmax=150)
modes.bridge_modes(sc)

# %% [markdown]
# ## The sweep: 298 passages

# %%
table = studies.speed_sweep(studies.SPEEDS, progress=session.progress)
table.groupby("with_track")[["speed", "dt"]].agg(["count", "min", "max"])

# %% [markdown]
# **About the `warnings` column.** In most passages a wheel-rail force goes briefly tensile,
# mostly when a wheel leaves the bridge: the rails end at the bridge ends (the approaches are
# rigid: the paper's equations carry the track in the span's sine modes, although its text
# describes a track that continues), where the slope of the deflected rail jumps, and the
# linear contact spring is pulled for an instant. A real wheel would lift off; the linear
# contact model does not represent that (see the README). It shows in the contact forces,
# which these studies do not use. The sweep keeps each run's messages in its `warnings`
# column; we count them here rather than print them.

# %%
studies.warning_counts(table)

# %% [markdown]
# Are the car-body and bridge outputs affected? A contact spring four times softer than the
# linearised Hertz spring makes the wheel's impact at the bridge end much softer; the peaks of
# the reference passage hardly change:

# %%
contact = studies.runs({"Hertz, about 1.2e9 N/m": {}, "3e8 N/m": {"contact.stiffness": 3e8}})
plotting.peak_table(contact, studies.PANEL + ["car0.sway.acc", "car0.pitch.acc"])

# %% [markdown]
# ## Interactive: one speed
#
# Move the `speed` slider (m/s). Left: the histories of both models at that speed (to one
# second after the last axle has left the bridge). Right: the swept peak curves, with circles
# at the chosen speed; the circles are the peaks of the histories on the left, so they sit on
# the curves.
#
# The panel needs a running kernel: a passage is computed when you release the slider (and
# cached). The text under the slider prints the case, the overrides and the peaks of the run,
# so any setting can be re-run with `tt.simulate(tt.load_case(case, overrides))`. The static
# figure below the panel is the same plotting function at the panel's starting setting.

# %%
panel = widgets.Panel(
    "paper",
    [widgets.slider("speed", 83, 2, 150, 1, description="speed (m/s)")],
    compute=studies.track_pair,
    draw=lambda runs: plotting.sweep_panel(runs, table, "speed", studies.PANEL, marks=marks),
    peaks=studies.PANEL,
)
panel

# %%
fig = panel.snapshot()
figures.save_figure(fig, "fig14_speed_panel")

# %% [markdown]
# ## Fig. 14: car-body displacement and acceleration against speed
#
# Vertical (bounce) and lateral (sway) displacement and acceleration of the car body.

# %%
fig = plotting.plot_sweep(table, "speed", studies.CAR_BODY, marks=marks)
figures.save_figure(fig, "fig14_speed_car_body")

# %% [markdown]
# The bounce grows with speed up to a maximum in the mid-forties and falls beyond; near the
# first critical speed (18-19 m/s) bounce and acceleration have a local maximum. The two
# models differ little: the track changes the car-body response by a few percent. Sway is
# largest at low speeds (7-8 m/s).
#
# ## Fig. 15: car-body rotations against speed

# %%
fig = plotting.plot_sweep(table, "speed", studies.ROTATION, marks=marks)
figures.save_figure(fig, "fig15_speed_rotation")

# %% [markdown]
# Roll follows sway (Fig. 14b), as in the paper. Pitch is largest around 58-61 m/s.
#
# ## Fig. 16: bridge midpoints against speed

# %%
fig = plotting.plot_sweep(table, "speed", studies.BRIDGE, marks=marks)
figures.save_figure(fig, "fig16_speed_bridge")

# %% [markdown]
# The midpoints have a local maximum near the first critical speed and a broad maximum in
# the sixties. At low speed the response is quasi-static; at 5 m/s, where the car crosses the
# midspan slowly, both models give the same deflection, because the track passes the whole
# weight of the car down to the girder:

# %%
table[table["speed"] == 5][["with_track", "peak.bridge.right.mid", "peak.bridge.left.mid"]]

# %% [markdown]
# ## Where the peaks are
#
# The paper names two acceleration maxima and two bridge maxima, close to the first two
# critical speeds. We split the speed range halfway between the right beam's $v_{cr,1}$ and
# $v_{cr,2}$ and take, in each part, the most prominent local maximum of the curve (its height
# above the surrounding curve), so that a curve still rising at the split does not count.

# %%
edges = studies.speed_bands(sc)
print("bands (m/s):", [round(e, 1) for e in edges])
studies.band_peaks(table, "speed", "car0.bounce.acc", edges)

# %%
studies.band_peaks(table, "speed", "bridge.right.mid", edges)

# %% [markdown]
# ## Paper vs ours
#
# Every number the paper's text quotes for this study (`ttbis_core.paper.QUOTED`), ours next to
# it and the difference in percent. Our bridge and vehicle parameters are partly published and
# partly reconstructed (the paper's Tables 1, 3 and 4 are missing; see `data/*.toml`), and no
# constant was tuned to meet the paper's numbers.

# %%
notebook.table(studies.speed_versus_paper(table, sc), digits=3)

# %% [markdown]
# **Why they differ.**
#
# - *Car-body bounce, magnitude.* Our maximum is about 0.04 m; the paper's Fig. 14a gives
#   6.3e-3 m (TBI) and 5.12e-3 m (TTBIS). Our curve passes about 0.026 m at 83 m/s, in line with
#   the paper's own Fig. 10 (0.025 and 0.024 m at 300 km/h). A curve that peaks at 6.3e-3 m
#   cannot pass through 0.024 m at 83 m/s, so Fig. 14a must show another measure of the
#   car-body displacement (for instance the motion about the quasi-static sag); the text does
#   not say which. We report the displacement from static equilibrium, as in every other
#   notebook. The *speed* of the maximum (44-46 m/s) agrees with the paper's 45 m/s.
# - *Acceleration peaks.* The first (19-20 m/s) agrees with the paper's 18-20 m/s and with
#   $v_{cr,1}$ = 18.1-18.7 m/s. Above 45 m/s our acceleration forms a broad plateau up to about
#   100 m/s, with only small local maxima; the most prominent one is at 51 m/s (TBI) and
#   91 m/s (TTBIS), while the paper reports 69 and 66 m/s. Which local maximum of a plateau is
#   the highest depends on details (the irregularity, the reconstructed suspension damping).
# - *Bridge midpoint.* The first peak (18-19 m/s) agrees with the paper's 20 m/s. The second
#   (64-67 m/s) is below the paper's 75 m/s. The paper relates it to $v_{cr,2}$ = 72-75 m/s;
#   but mode 2 has a node at midspan, so a midspan maximum there is mode 1 amplified by the
#   passage, whose speed depends on the girder's mass and stiffness, which we reconstructed.
#   The TBI maximum (0.046 m) is 14 % below the paper's 0.053 m. The TTBIS maximum is about
#   the same as the TBI one in our model but half of it in the paper's: the track cannot change
#   the quasi-static part of the deflection (the whole weight still reaches the girder, see
#   the 5 m/s values above), and our girders (1e4 kg/m each, reconstructed) are almost nine
#   times heavier than the track on them (about 1.2e3 kg/m per rail: rail, sleepers, ballast),
#   so it changes the dynamic part little. A halving, as in the
#   paper, would need a different bridge or a different load path in the paper's TTBIS model,
#   which its text does not describe.
#
# ## What we learned
#
# - The car-body bounce peaks near 45 m/s and the accelerations and bridge midpoints have a
#   local maximum at the first critical speed (about 18-19 m/s), as the paper finds; the
#   speeds of these maxima agree with the paper's within a few m/s.
# - Modelling the track changes the peak responses of the car body and of the bridge by a
#   few percent across the whole speed range with our parameters; it shifts the bridge
#   maxima to slightly lower speeds (the track's mass lowers the frequencies).
# - Two of the paper's numbers cannot be reproduced and look inconsistent with its own
#   figures: the car-body bounce of Fig. 14a (4 times below Fig. 10's at 83 m/s) and a TTBIS
#   bridge deflection of half the TBI one (the quasi-static part cannot change).
# - Above 45 m/s the car-body acceleration has no single peak in our model but a plateau.
