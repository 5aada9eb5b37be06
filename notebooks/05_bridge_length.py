# %% [markdown]
# # 05 Bridge length: spans from 5 to 150 m at 300 km/h (paper Fig. 17-21)
#
# **Question.** How does the span of the bridge change the responses of the car body and of
# the bridge, with and without track, at 300 km/h?
#
# **How the bridge changes with its span.** The paper does not say. We take the
# straightforward reading: the beams keep the reference beams' flexural rigidity $EI$ and
# mass $\mu$ (`data/bridge.toml`), so their frequencies fall as $1/L^2$ ($f_1$ = 0.90 Hz at
# 50 m, 5.65 Hz at 20 m, 0.10 Hz at 150 m) and their static sag grows as $L^3$. A real long
# span would be much stiffer; the long-span end of our sweep follows from this reading, not
# from a design.
#
# **Resolution, as in the paper.** Histories for $L$ = 20, 40, 60 and 80 m, both models
# (Fig. 17-19); peaks for $L$ = 5 to 150 m in 1 m steps, both models: 292 passages of 10 s
# (Fig. 20-21). Short spans are stiff: where the case's time step is beyond the RK4
# stability limit ($L \le$ 7 m), the run uses 0.8 times the limit (`studies.stable_dt`).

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
from ttbis_core import figures, notebook, plotting, studies, widgets

session = notebook.setup()

# %% [markdown]
# The parameters that matter here, read from `data/` by `studies.parameters`:

# %%
studies.parameters({"speed": 300 / 3.6})

# %% [markdown]
# The span in the table is the reference; here it varies.
#
# ## Resonant spans
#
# At a fixed speed $v$, Eq. 20 with $f_j(L) = f_j(1\,\mathrm{m}) / L^2$ gives the spans at
# which $d f_j = v$: $L = \sqrt{d\, f_j(1\,\mathrm{m}) / v}$ (right and left beam, modes 1
# and 2). They are marked in the sweep figures.

# %%
sc = tt.load_case("paper")
marks = studies.resonant_lengths(sc, speed=sc.speed, lmax=150)
marks

# %% [markdown]
# ## Fig. 17-19: four spans, histories

# %%
spans = studies.span_runs((20.0, 40.0, 60.0, 80.0), speed=sc.speed)
fig = plotting.side_by_side(spans, studies.CAR_BODY, tmax=3.0)
figures.save_figure(fig, "fig17_span_car_body")

# %% [markdown]
# The longer the span, the deeper and later the car body's largest excursion: the car rides
# the sagging bridge down and up again. Short spans hardly move the car body (at 20 m the
# bridge sags by under a millimetre).

# %%
fig = plotting.side_by_side(spans, studies.ROTATION, tmax=3.0)
figures.save_figure(fig, "fig18_span_rotation")

# %%
fig = plotting.side_by_side(spans, studies.BRIDGE, tmax=3.0)
figures.save_figure(fig, "fig19_span_bridge")

# %% [markdown]
# Where the wheel-rail force went most tensile in these runs (negative: tension), at which
# time and where: `x` just beyond `L` is a wheel leaving the bridge, where the rail's slope
# jumps (see the README on this limitation). The car-body and bridge outputs hardly depend on it
# (notebook 04 checks this with a softer contact spring); the contact forces themselves are
# not to be trusted there.

# %%
studies.contact_loss({f"{m}, {k}": r for m, g in spans.items() for k, r in g.items()})

# %% [markdown]
# ## The sweep: 292 passages

# %%
table = studies.span_sweep(studies.LENGTHS, speed=sc.speed, progress=session.progress)
table[table["dt"] < sc.dt][["with_track", "bridge.length", "dt"]]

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
# ## Interactive: one span
#
# Move the `bridge.length` slider (m). Left: the histories of both models for that span.
# Right: the swept peak curves with circles at the chosen span. The time step is set for each
# span (smaller for short spans, see above) and printed with the overrides.
#
# The panel needs a running kernel: a passage is computed when you release the slider (and
# cached). The text under the slider prints the case, the overrides and the peaks of the run,
# so any setting can be re-run with `tt.simulate(tt.load_case(case, overrides))`. The static
# figure below the panel is the same plotting function at the panel's starting setting.

# %%
panel = widgets.Panel(
    "paper",
    [widgets.slider("bridge.length", 50, 5, 150, 1, description="span L (m)")],
    compute=studies.track_pair,
    draw=lambda runs: plotting.sweep_panel(
        runs, table, "bridge.length", studies.PANEL, marks=marks
    ),
    peaks=studies.PANEL,
    transforms={"bridge.length": studies.StableDt("bridge.length")},
)
panel

# %%
fig = panel.snapshot()
figures.save_figure(fig, "fig20_span_panel")

# %% [markdown]
# ## Fig. 20-21: peaks against the span

# %%
fig = plotting.plot_sweep(table, "bridge.length", studies.CAR_BODY, marks=marks)
figures.save_figure(fig, "fig20_span_car_body")

# %% [markdown]
# The car-body bounce is small (under 1 mm, from the irregularity) on short spans and starts
# to rise steeply at about 26-27 m, past the first resonant span (23.3-23.7 m), as the
# paper notes ("rises with the bridge length being approximately 26 m"). Because $EI$ is kept,
# it then grows with the static sag; the difference between the models grows with the span,
# as the paper concludes. The lateral displacement rises to a first maximum at 75-90 m (the
# paper: it rises up to 75 m and then stays about the same); ours falls again and then grows
# steeply beyond 115 m, where the right and left beams (of slightly different stiffness) sag
# by tens of centimetres and so by visibly different amounts. On short spans the lateral
# motion comes from the irregularity alone.

# %%
fig = plotting.plot_sweep(table, "bridge.length", studies.ROTATION, marks=marks)
figures.save_figure(fig, "fig21_span_rotation")

# %% [markdown]
# Roll follows sway; the roll acceleration grows only beyond about 110 m in ours (the paper:
# from 75 m). The bridge midpoints themselves (not a figure of the paper) show the $L^3$
# growth of the sag of a bridge that keeps its cross-section:

# %%
fig = plotting.plot_sweep(table, "bridge.length", studies.BRIDGE, marks=marks)
figures.save_figure(fig, "fig21_span_bridge")

# %% [markdown]
# ## Paper vs ours
#
# Every number the paper's text quotes for this study (`ttbis_core.paper.QUOTED`), ours next to
# it and the difference in percent. Our bridge and vehicle parameters are partly published and
# partly reconstructed (the paper's Tables 1, 3 and 4 are missing; see `data/*.toml`), and no
# constant was tuned to meet the paper's numbers.

# %%
notebook.table(studies.span_versus_paper(spans), digits=3)

# %% [markdown]
# **Why they differ.** For 40 m our maxima are within 3 % of the paper's and for 60 m within
# 14 %; the times of the maxima for 40-80 m agree within 3 %, since they are set by when the
# car is over the sagging midspan. For 80 m ours are 22-31 % larger: with $EI$ fixed, the
# sag grows as $L^3$, and how much stiffer the paper's longer bridges were (if at all) is not
# stated. For 20 m the bridge sags by less than a millimetre, so the car body's largest motion
# (under 1 mm, from the irregularity) comes after the car has left the bridge, at 1.3 s,
# instead of the paper's 0.5 s, when the car leaves it; the values, 0.9 mm against 1 mm, agree.
#
# ## What we learned
#
# - With the bridge's cross-section kept, the span is the strongest parameter of all: the car
#   body's and the bridge's displacements grow steeply with it, and the difference between
#   TBI and TTBIS grows with the span, as the paper concludes (with our parameters up to
#   about 17 % in the car-body bounce at 150 m).
# - The car-body bounce starts to grow at about 26 m, past the span at which the first
#   critical speed equals 300 km/h (23.3 m).
# - For spans up to about 50 m the two models' curves lie almost on top of each other (the
#   relative differences are larger only where the responses are tiny): the track can be left
#   out there, as the paper says.
# - The paper's four quoted maxima are matched within 15 % for 20-60 m and their times for
#   40-80 m within 3 %; beyond that the missing bridge data decide.
