# %% [markdown]
# # 09 A viaduct of several spans: resonance of a regular train
#
# **Question.** A train of identical cars, one every `D` metres, loads each span at the rate
# `v / D`. When that rate is the span's first natural frequency `n0` divided by a whole
# number `i`, each car adds to the vibration the cars before it left: the girders resonate
# at `v = n0 D / i`. Does the discrete track's multi-span viaduct show it, and where?
#
# **Model variant.** The case `viaduct` lightened for a quick sweep: three simply supported
# spans of 25 m (the case has five), six of the paper's cars (`D` = 25.16 m), 10 m of track on
# embankment each side (the cars behind it start on the track beyond the line's start and
# roll onto the line), smooth rails, one rail element per sleeper spacing and a step of
# 5e-4 s (the girders' low-frequency response; the contact forces are not converged at these
# settings).

# %%
# %matplotlib inline
from ttbis_core import (
    assess,
    assess_plot,
    deck_acceleration,
    discrete_plot,
    discrete_study,
    eurocode_study,
    figures,
    notebook,
    widgets,
)
from ttbis_core.cases import load_case, with_overrides

session = notebook.setup()

# %%
discrete_plot.line_schematic(load_case("viaduct"))
# %% [markdown]
# ## The span's frequency and the resonance speeds

# %%
sc = load_case("viaduct", discrete_study.LIGHT_VIADUCT)
n0 = discrete_study.first_frequency(sc)
resonances = discrete_study.resonance_speeds(sc)
print(f"n0 = {n0:.3f} Hz (the girders with the track on them)")
resonances.to_frame()

# %% [markdown]
# ## A speed sweep around the first resonance

# %%
v1 = resonances[1]
factors = [0.8, 1.0, 1.2] if session.test else [0.7, 0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.3]
sweep = discrete_study.viaduct_sweep([f * v1 for f in factors])
sweep.round(4)

# %%
discrete_plot.viaduct_plot(sweep, resonances[[1]])
# %% [markdown]
# ## The deck acceleration within EN 1990 A2's frequency range
#
# The finite-element girders carry every frequency of their mesh; EN 1990 A2 counts the deck
# acceleration up to max(30 Hz, 1.5 f1, f3). At the resonance, each girder's mid-span
# acceleration raw and through that low-pass (`ttbis_core.deck_acceleration`):

# %%
at_resonance = discrete_study.viaduct_passage(with_overrides(sc, {"speed": v1}))
deck = deck_acceleration.deck_acceleration_peaks(at_resonance)
print(deck["filter"].iloc[0])
deck.drop(columns="filter").round(3)

# %% [markdown]
# **Reading.** At the resonance the girders answer in their first mode: the content above the
# code's range changes the peaks by a few parts in ten thousand, and about 6 m/s^2 is well
# above the 3.5 m/s^2 EN 1990 A2 allows on ballasted track.

# %% [markdown]
# ## The Eurocode check on the track: simply supported or continuous spans
#
# `assess --model moving-force-track` runs HSLM-A1 as moving forces over the whole case
# `viaduct-hslm` (five spans of 25 m, 100 m of track on embankment each side, the rails on
# their pads and sleepers) at each speed, at a step of 1/50 of the period of the EN 1990 A2
# frequency limit (the deck's deflection and low-passed acceleration within 0.04 % and
# 0.36 % of runs at 1e-4 s, README). Then the same girders continuous over the four
# intermediate supports, their f1 and f3 from the eigen-analysis of the continuous girder.
# The paper has no viaduct: what is checked against what is listed in README (a two-span
# modal reference for the continuous girders).

# %%
speeds = "200:340:20" if session.test else "150:400:5"
checks = {
    support: assess.assess(
        "viaduct-hslm",
        "HSLM-A1",
        speeds,
        {"bridge.continuous": continuous},
        model="moving-force-track",
        progress=False,
    )
    for support, continuous in (("simply supported", False), ("continuous", True))
}
eurocode_study.assessments_table(checks).round(3)

# %%
fig = assess_plot.envelopes_plot(checks)
figures.save_figure(fig, "fig_viaduct_supports_envelope")

# %% [markdown]
# **Reading** (the full run, 150 to 400 km/h every 5 km/h; the test run takes every 20 km/h
# from 200 to 340). f1 is the same, 3.42 Hz: the continuous girder's first mode alternates
# from span to span, each span as if simply supported. So HSLM-A1's deflection peaks at the
# same speed, 220 km/h, and continuity lowers it by 40 % (12.4 to 7.5 mm), as it lowers the
# static deflection by 38 % (4.8 to 3.0 mm). The acceleration's peak moves: 3.95 m/s^2 at
# 230 km/h on simply supported spans, 3.05 m/s^2 at 320 km/h on the continuous girder,
# whose next four modes lie between 1.11 and 2.10 f1 (at 1.39 f1 HSLM-A1's 18 m coaches
# resonate at about 310 km/h). f3 is in that cluster, so the frequency limit is 30 Hz.

# %% [markdown]
# ## Try it: speed
#
# The girder's deflection at each span's mid-span during one passage; move the speed across
# the resonance `n0 D` (about 86 m/s).

# %%
panel = widgets.Panel(
    "viaduct",
    [widgets.slider("speed", round(v1), 50, 110, 2, description="speed (m/s)")],
    compute=discrete_study.viaduct_passage,
    draw=discrete_plot.span_histories_plot,
    peaks=["bridge.right.span2.mid", "bridge.right.span2.mid.acc"],
    base=discrete_study.LIGHT_VIADUCT,
)
panel

# %% [markdown]
# ## What we learned
#
# * The peak girder acceleration of every span rises sharply at `v = n0 D` and falls on both
#   sides, about three times lower 20 % away: the regular train's resonance, as EN 1991-2
#   expects it, appears in the coupled model with the track on the girders. `n0` must be the
#   frequency of the girders with the track's mass on them (3.42 Hz), not the bare girders'
#   (3.62 Hz).
# * Behind the resonance the vibration of each span builds up car after car and rings on
#   after the train has left.
# * The Eurocode check runs on the track itself (`assess --model moving-force-track`), at a
#   step of the frequency limit rather than the track's own. Made continuous over its
#   supports, the viaduct keeps its first frequency and resonance speed, but deflects 40 %
#   less and its largest acceleration moves to the higher speeds of its next modes.
# * Filtered to EN 1990 A2's frequency range the resonant peaks hardly change (the first mode
#   carries them); they fail the ballasted-track limit of 3.5 m/s^2 by a wide margin.
