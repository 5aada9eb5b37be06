# %% [markdown]
# # 06 Track stiffness: rail pads and ballast (paper Fig. 22-23)
#
# **Question.** How do the stiffness of the rail pads $k_p$ and of the ballast $k_b$ change the
# car body's response?
#
# **Model variant.** TTBIS (with track), one car at 300 km/h on the 50 m bridge
# (`data/paper.toml`). $k_p$ and $k_b$ at 0.1, 0.5, 1, 2 and 10 times the paper's values
# ($k_p$ = 1.2e8 N/m, $k_b$ = 2.4e8 N/m per rail seat, `data/track.toml`), one at a time; ten
# passages of 10 s (the reference passage is in both sets).
#
# **Time step.** Stiffer pads raise the track's highest frequencies: at 10 $k_p$ the RK4
# stability limit falls below the case's time step, and the step the rail and contact channels
# need to converge falls further. Each run uses
# $\min(\Delta t_{case},\ 0.8\,\Delta t_{RK4\,limit},\ \Delta t_{accuracy})$
# (`studies.stable_dt`).

# %%
# %matplotlib inline
import ttbis_core as tt  # noqa: F401 (for your own runs: tt.simulate(tt.load_case(...)))
from ttbis_core import figures, notebook, plotting, studies, widgets

session = notebook.setup()

# %% [markdown]
# The parameters that matter here, read from `data/` by `studies.parameters`:

# %%
studies.parameters({"speed": 300 / 3.6}, names=["speed", "duration", "dt", "with_track", "track."])

# %% [markdown]
# ## Fig. 22: rail-pad stiffness

# %%
kp = studies.stiffness_runs("track.kp", studies.FACTORS)
studies.time_steps(kp)

# %%
fig = plotting.histories(kp, studies.CAR_BODY + ["car0.pitch", "car0.roll"], ncols=2, tmax=10.0)
figures.save_figure(fig, "fig22_pad_stiffness")

# %%
plotting.peak_table(kp, studies.CAR_BODY + ["car0.pitch", "car0.roll"])

# %% [markdown]
# The curves lie almost on top of each other: in our model the pad stiffness hardly changes
# the car body's response, even at 0.1 $k_p$ (the paper: 0.035 against 0.024 m, and a roll
# 5-6 times larger with the soft pads; ours rolls the same). Two reasons:
#
# 1. The rails, like every layer, are represented by the span's sine modes (the paper's four
#    modes, half-wavelengths of 12.5 m and more). A rail cannot bend locally under a wheel in
#    these modes, so the pads act only through the span-wide deformation of the pad layer,
#    which is small next to the girder's.
# 2. Even locally the effect is small: an infinite rail on pads, ballast and subgrade in
#    series sags under one static wheel load by

# %%
studies.local_track_deflection(studies.FACTORS)

# %% [markdown]
# so softening the pads ten times adds about a millimetre under each wheel. The check below
# lets the rails bend locally, with 60 sine modes instead of 4 (half-wavelength 0.83 m, of
# the order of the rail's characteristic length; it needs a smaller time step):

# %%
fine = studies.stiffness_runs("track.kp", (0.1, 1.0), base={"modes": 60})
columns = ["car0.bounce", "car0.bounce.acc", "rail.right.mid"]
plotting.peak_table(fine, columns).join(studies.time_steps(fine))

# %% [markdown]
# With local bending the soft pads add about 1.5 mm to the car-body bounce (5 %), as the
# estimate above suggests, far from the paper's 11 mm (0.035 against 0.024 m).
#
# ## Fig. 23: ballast stiffness

# %%
kb = studies.stiffness_runs("track.kb", studies.FACTORS)
studies.time_steps(kb)

# %%
fig = plotting.histories(kb, studies.CAR_BODY + ["car0.pitch", "car0.roll"], ncols=2, tmax=10.0)
figures.save_figure(fig, "fig23_ballast_stiffness")

# %%
plotting.peak_table(kb, studies.CAR_BODY + ["car0.pitch", "car0.roll"])

# %% [markdown]
# As in the paper, the ballast stiffness leaves the car body's displacement and acceleration
# almost unchanged. The paper also sees less roll with soft ballast; ours does not change.
#
# *The paper and our model differ after the bridge.* The paper describes the soft-pad car
# still oscillating after it has left the bridge, "as the train only runs on the track after
# 2 s". Its equations, and ours, carry the track in the span's sine modes: the track ends at
# the abutments, and after the bridge our car runs on rigid ground, where the pads no longer
# act (README, "What the paper says").

# %% [markdown]
# Where the wheel-rail force went most tensile in these runs (negative: tension), at which
# time and where: `x` just beyond `L` is a wheel leaving the bridge, where the rail's slope
# jumps (see the README on this limitation). The car-body and bridge outputs hardly depend on it
# (notebook 04 checks this with a softer contact spring); the contact forces themselves are
# not to be trusted there.

# %%
studies.contact_loss({**kp, **kb})

# %% [markdown]
# ## Interactive: pad and ballast stiffness
#
# The two sliders are factors of the reference stiffnesses ($k_p$ = 1.2e8 N/m,
# $k_b$ = 2.4e8 N/m). Each setting is drawn against the reference at the same time step; the
# time step is the one stable for the stiffest setting (10 and 10), used for every setting of
# the panel.
#
# The panel needs a running kernel: a passage is computed when you release the slider (and
# cached). The text under the slider prints the case, the overrides and the peaks of the run,
# so any setting can be re-run with `tt.simulate(tt.load_case(case, overrides))`. The static
# figure below the panel is the same plotting function at the panel's starting setting.

# %%
factors = studies.factor_transforms(["track.kp", "track.kb"])
reference = {**factors["track.kp"](1.0), **factors["track.kb"](1.0)}
panel = widgets.Panel(
    "paper",
    [
        widgets.slider("track.kp", 1.0, 0.1, 10.0, 0.1, description="k_p / 1.2e8 N/m"),
        widgets.slider("track.kb", 1.0, 0.1, 10.0, 0.1, description="k_b / 2.4e8 N/m"),
    ],
    compute=lambda sc: studies.reference_setting_pair(sc, reference, label="reference k_p, k_b"),
    draw=lambda runs: plotting.setting_versus_reference(runs, studies.CAR_BODY),
    peaks=["car0.bounce", "car0.bounce.acc", "car0.sway"],
    base={"dt": studies.panel_dt([{**factors["track.kp"](10.0), **factors["track.kb"](10.0)}])},
    transforms=factors,
)
panel

# %%
fig = panel.snapshot()
figures.save_figure(fig, "fig22_track_panel")

# %% [markdown]
# ## Paper vs ours
#
# Every number the paper's text quotes for this study (`ttbis_core.paper.QUOTED`), ours next to
# it and the difference in percent. Our bridge and vehicle parameters are partly published and
# partly reconstructed (the paper's Tables 1, 3 and 4 are missing; see `data/*.toml`), and no
# constant was tuned to meet the paper's numbers.

# %%
notebook.table(studies.stiffness_versus_paper(kp, studies.FACTORS), digits=3)

# %% [markdown]
# **Why they differ.** For the stiffer pads (0.5 to 10 $k_p$) our car-body bounce is 7 % above
# the paper's "almost 0.024 m" and the acceleration 7-8 % below its "about 0.8 m/s²"; these
# are the reference passage's differences (notebook 03), from the partly published, partly
# reconstructed vehicle and bridge data. For 0.1 $k_p$ the paper's response grows by half (0.035 m,
# 1.1 m/s²); ours grows by 2 % (5 % with locally bending rails). A pad ten times softer adds
# about a millimetre of track deflection under a wheel (estimate above), so the paper's
# 11 mm more car-body sag needs a softer track than the pad alone gives in our model, or a
# different track model; the paper's Table 3 with the other track parameters is missing, and we
# used published values (Zhai et al.) for them.
#
# ## What we learned
#
# - With the paper's stiffnesses and published track masses, the rail pads and the ballast
#   barely change the car body's response: the car rides the bridge's sag (tens of
#   millimetres), next to which the track's own deflection (about a millimetre) is small.
# - With the paper's four sine modes the rail cannot bend locally; with 60 modes the soft
#   pads add about 5 % to the car-body bounce, consistent with a simple beam-on-foundation
#   estimate.
# - Stiff pads raise the track's frequencies: at 10 $k_p$ RK4 is stable below about 4.3e-4 s
#   but needs about 1e-4 s for converged rail and contact channels, and the study uses that
#   step (`studies.stable_dt`), smaller than the case's 2.5e-4 s.
# - The paper's large effect of soft pads (+46 % displacement, +38 % acceleration) is not
#   reproduced.
