# %% [markdown]
# # 03 With and without track at 300 km/h (paper Fig. 10-13 and Table 5)
#
# **Question.** How much does modelling the ballasted track (TTBIS: rails on pads, sleepers,
# ballast and subgrade) change the car body's and the bridge's responses, compared with rails
# fixed to the bridge (TBI), when one car crosses the 50 m bridge at 300 km/h? And what are the
# bridge's natural frequencies and the critical speeds they imply (Table 5)?
#
# **Model variant.** The paper's reference case, `with_track` true (TTBIS) and false (TBI);
# 10 s of analysis (the car has left the bridge after 0.84 s), RK4 at the reference case's
# time step (see notebook 02), the seeded random irregularity (results that depend on it
# depend on the seed).

# %%
# %matplotlib inline
import warnings

import pandas as pd

import ttbis_core as tt
from ttbis_core import figures, modes, notebook, plotting, studies, widgets

session = notebook.setup()

# %% [markdown]
# ## Parameters
#
# Bridge, track, contact and irregularity, then the car (from `data/train.toml`). The bridge
# beams' `EI` are reconstructed from Table 5's frequencies with an assumed mass of 1e4 kg/m
# per beam; most track values are published, not the paper's (its Table 3 is missing from
# our copy).

# %%
sc = tt.load_case("paper")
plotting.parameter_table(
    sc, ["speed", "duration", "dt", "bridge.", "track.", "contact.", "irregularity."]
)

# %%
plotting.parameter_table(sc, ["vehicle."])

# %% [markdown]
# ## The two passages

# %%
runs = studies.track_pair(sc)
crossing = plotting.crossing_time(sc)
peaks = plotting.peak_table(
    runs,
    [
        "car0.bounce",
        "car0.bounce.acc",
        "car0.sway",
        "car0.sway.acc",
        "car0.pitch",
        "car0.roll",
        "bridge.right.mid",
        "bridge.left.mid",
    ],
)
peaks.T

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
# ## Try it: speed and rail pad stiffness
#
# The panel runs the TTBIS passage for the sliders' setting and the TBI passage for the same
# setting (without track the pads do not exist, so only the speed matters there). Speed in
# m/s; pad stiffness as a factor of the reference `k_p = 1.2e8 N/m`. The time axis ends 1 s
# after the last axle has left the bridge.

# %%
kp = sc.track.kp
panel = widgets.Panel(
    "paper",
    [
        widgets.slider("speed", sc.speed, 2.0, 150.0, 1.0, description="speed (m/s)"),
        widgets.slider("track.kp", 1.0, 0.1, 10.0, 0.1, description="pad stiffness / 1.2e8 N/m"),
    ],
    compute=studies.track_pair,
    draw=lambda runs: plotting.track_comparison(
        runs, ["car0.bounce", "car0.bounce.acc", "bridge.right.mid"], window=plotting.passage_window
    ),
    peaks=["car0.bounce", "car0.bounce.acc", "car0.sway", "bridge.right.mid"],
    transforms={"track.kp": lambda factor: {"track.kp": factor * kp}},
)
panel

# %% [markdown]
# ## Car body: vertical and lateral (paper's Fig. 10)
#
# Made with the same plotting function as the panel, at the reference setting. Downward and
# rightward positive.

# %%
window = {"tmax": 3.0, "marks": {"last axle leaves": crossing}}
fig = plotting.histories(
    runs, ["car0.bounce", "car0.sway", "car0.bounce.acc", "car0.sway.acc"], ncols=2, **window
)
figures.save_figure(fig, "fig10_car_body")

# %% [markdown]
# ## Car body: pitch and roll (paper's Fig. 11)
#
# Pitch positive nose up, roll positive right side down.

# %%
fig = plotting.histories(
    runs, ["car0.pitch", "car0.roll", "car0.pitch.acc", "car0.roll.acc"], ncols=2, **window
)
figures.save_figure(fig, "fig11_car_body_rotation")

# %% [markdown]
# ## Bridge midpoints (paper's Fig. 12)
#
# The two beams differ slightly in stiffness (Table 5), and the two rails have independent
# irregularities. After the car has left, the bridge vibrates freely in its first mode; with
# track it does so more slowly, because the track's mass (about 12 % of the beam's) moves with
# it.

# %%
fig = plotting.histories(
    runs, ["bridge.right.mid", "bridge.left.mid"], ncols=2, width=10.5, **window
)
figures.save_figure(fig, "fig12_bridge_midpoint")

# %% [markdown]
# ## After the car has left the bridge (paper's Fig. 13)
#
# The whole 10 s: the car needs `(L + d) / v` = (50 + 20) m / 83.3 m/s = 0.84 s to cross, and
# then runs on the rigid approach with the irregularity continuing, so its car body settles in
# its own (suspension) frequencies while the bridge rings down (1 % damping in its first mode,
# mass-proportional as in the paper's Eq. 5, so 0.25 % in its second).
#
# *The paper and our model differ here.* The paper's text describes the train still
# oscillating on a flexible track after the bridge ("minimal oscillations continue in the
# simulation analysis with the track"); its equations, and ours, carry the track in the span's
# sine modes only, so after the bridge our car runs on rigid ground. The late oscillations of
# our TTBIS car come from the bridge and the irregularity, not from a track beyond the bridge.

# %%
fig = plotting.histories(
    runs, ["car0.bounce", "car0.bounce.acc"], marks={"last axle leaves": crossing}
)
figures.save_figure(fig, "fig13_after_bridge")

# %%
fig = plotting.histories(
    runs, ["bridge.right.mid"], marks={"last axle leaves": crossing}, panel_letters=False
)

# %% [markdown]
# ## Bridge frequencies and critical speeds (paper's Table 5)
#
# Eq. 19, `f_j = j^2 pi / (2 L^2) sqrt(EI / mu)`, for each bare beam, and Eq. 20,
# `v_cr = d f_j / i` with `d` = 20 m (first to last axle) and `i` = 1. Our beams are
# reconstructed from this very table, so agreement is by construction; the last column is what
# the same formula gives if the track's mass (rail, sleepers and ballast, about 12 % of the
# beam's) moved with the beam, which lowers the frequencies of the TTBIS structure by about
# 5 %.

# %%
table5 = modes.bridge_modes(sc)
track_mass = sc.track.rail.mu + (sc.track.ms + sc.track.mba) / sc.track.spacing
beams = {"right": sc.bridge.right, "left": sc.bridge.left}
table5["frequency with track mass (Hz)"] = [
    modes.beam_frequency(beams[b].EI, beams[b].mu + track_mass, sc.bridge.length, j)
    for b, j in zip(table5["beam"], table5["mode"], strict=True)
]
table5.set_index(["beam", "mode"])

# %% [markdown]
# ## Paper vs ours
#
# The peaks are the largest absolute values over the 10 s, at every time step. The
# differences are discussed below the table.

# %%
notebook.table(studies.track_versus_paper(runs, sc))

# %% [markdown]
# ### Where our sway comes from
#
# The same TTBIS passage with smooth rails, with two equal beams (both with the right beam's
# `EI`), and with both.

# %%
sources = {
    "reference case": {},
    "smooth rails": {"irregularity": False},
    "equal beams": {"bridge.EI": sc.bridge.right.EI},
    "smooth rails, equal beams": {"irregularity": False, "bridge.EI": sc.bridge.right.EI},
}
sway = pd.DataFrame(
    {
        name: studies.cached_simulate(tt.load_case("paper", ov)).peaks()[
            ["car0.sway", "car0.roll", "car0.sway.acc", "car0.roll.acc"]
        ]
        for name, ov in sources.items()
    }
).T
sway

# %% [markdown]
# ### The geometric stiffness of the preloads
#
# Our model includes the linearised moment of the static preloads (the car body's weight acts
# 0.8 m above the air springs that carry it, which takes `m g h` = 3.3e5 N m/rad from its roll
# stiffness of about 1.6e6 N m/rad); the paper's printed equations leave it out. Its effect on
# the lateral peaks, with (`on`) and without (`off`) it:

# %%
studies.geometric_stiffness_effect()

# %% [markdown]
# **Why they differ.**
#
# - *Car-body bounce* is about 7 % above the paper's for both models, and, as in the paper,
#   slightly smaller with track. It is dominated by the quasi-static sag of the car body into
#   the deflecting bridge, so it mostly reflects the bridge's stiffness and the car's weight;
#   both are reconstructed (the beams' `EI` from Table 5 with an assumed mass of 1e4 kg/m, the
#   car from a published Shinkansen-type car), not the paper's missing Table 1.
# - *Car-body acceleration* is 6-12 % below the paper's. It depends on the irregularity
#   (ours: a seeded profile with a standard deviation of 1 mm; the paper's amplitude is not
#   stated) and on the suspension damping (published, not the paper's). In our model the track
#   changes it by less than 1 %; in the paper it drops by 6 %.
# - *Lateral outputs and the geometric stiffness.* The paper's printed equations omit the
#   geometric stiffness of the preloads, ours include it: it raises car-body roll by about
#   40 % and sway by about 8 % (table above), so part of the difference below is this term.
# - *Sway* is 25 (TBI) to 45 (TTBIS) times the paper's, and the track does not halve it. The
#   table above shows where ours comes from: mostly from **roll**, because the right beam is
#   7 % softer than the left (Table 5) and sags more, tilting the track; the two rails'
#   independent irregularities add the rest and most of the lateral acceleration. With equal
#   beams and smooth rails there is no lateral motion at all. Roll moves the car body sideways
#   because its lateral springs and the wheel-rail restraints act below its centre of gravity;
#   the paper's equations, whose lateral response is much smaller, appear to decouple sway
#   from roll. Our lateral, roll and yaw parameters are also the weakest-sourced (a published
#   ICE car), so compare the lateral trends, not their size.
# - *Table 5* agrees by construction (to the rounding of the printed values): our beams'
#   `EI` were derived from it.

# %% [markdown]
# ## What we learned
#
# - Modelling the ballasted track changes the car body's vertical response at 300 km/h on a
#   50 m span by a few per cent only: the track's layers are stiff compared with the
#   suspensions and the bridge, and the car body feels mostly the bridge's slow deflection.
#   The paper reaches the same conclusion for the displacement.
# - The bridge midpoint deflects slightly less with track, whose layers spread the wheel
#   loads and whose mass lowers the bridge's frequencies (by about 5 % if it moved with the
#   beam).
# - After the car has left (0.84 s), the car body settles within a few seconds while the
#   lightly damped bridge keeps ringing (Fig. 13's window).
# - Our lateral response is one to two orders of magnitude larger than the paper's: it is
#   roll-driven (the two beams differ, the rails' irregularities differ) and our equations keep
#   the roll-sway coupling below the centre of gravity; compare trends, not absolute lateral
#   values, with the paper.
# - The critical speeds of Table 5 (18, 72, 163 and 289 m/s for the right beam) come from the
#   bare beams; with the track's mass they would be about 5 % lower.
