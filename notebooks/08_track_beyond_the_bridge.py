# %% [markdown]
# # 08 The track beyond the bridge: the paper's model against the discrete track
#
# **Question.** The paper's track lives in the four sine modes of the span: the rails end at
# the abutments and the approaches are rigid. What changes when the rails run on past the
# bridge, on discrete pads and sleepers, over 30 m of track on embankment each side, for the
# car body, the girder, the wheel-rail force and the ballast force?
#
# **Model variants.** The case `paper` (RK4, the paper's track) and the case `discrete` (the
# same car, bridge, layers and irregularity; rails as finite elements on a pad at every
# sleeper, implicit Newmark at 1e-4 s, 2 elements per sleeper spacing with each element's
# own deflection under a wheel: every channel within 0.5 % of its converged value). The
# train starts 5 m before the bridge in static equilibrium on the flexible track, moving on
# with its static deflection (`track.start = "moving"`); the paper's starts at rest at the
# bridge entrance.

# %%
# %matplotlib inline
from ttbis_core import convergence, discrete_plot, discrete_study, notebook
from ttbis_core.cases import load_case

session = notebook.setup()

# %% [markdown]
# ## The reference passage at 300 km/h

# %%
runs = discrete_study.track_models()
discrete_study.peak_table(runs)

# %%
discrete_plot.histories_plot(
    runs, ["car0.bounce", "bridge.right.mid", "contact0.1.right", "ballast.right.max"]
)
# %% [markdown]
# **Reading.** The car body and the girders agree within 2 %: the car body rides about
# 0.6 mm lower on the flexible approach (the track's own deflection under its wheels, which
# the paper's model does not have), the girders deflect 0.4 % less. The contact force is
# where the models part: in the paper's model each wheel meets the slope of the deflected
# rail at the bridge ends, the force jumps to several times the static wheel load and goes
# tensile; on the discrete track it varies smoothly, with the sleeper-passing frequency
# `v / spacing` (139 Hz) and the irregularity, and never leaves compression.

# %% [markdown]
# ## A speed sweep
#
# The discrete track at a coarser step and mesh (2e-4 s, 1 element per spacing: every
# channel within 0.56 % of its peak at the defaults), to keep the sweep short.

# %%
speeds = (
    [50.0, 70.0, 83.33, 100.0] if session.test else [40.0, 50.0, 60.0, 70.0, 83.33, 90.0, 100.0]
)
sweep = discrete_study.speed_sweep(speeds)
sweep.round(5)

# %%
discrete_plot.sweep_plot(
    sweep, ["car0.bounce", "bridge.right.mid", "contact0.1.right", "contact minimum"]
)

# %% [markdown]
# ## Above 300 km/h: the wheels lift off
#
# The linear contact (the Hertz spring linearised at the static load) can pull. The Hertz
# law with lift-off (`contact.model = "hertz"`) cannot: the wheel leaves the rail and lands
# again. Both at 90 m/s, at a step of 5e-5 s (the landings' converged step).

# %%
laws = discrete_study.contact_laws(90.0)
discrete_study.contact_table(laws).round(2)

# %%
discrete_plot.histories_plot(laws, ["contact0.2.left", "wheelset0.2.bounce"])
# %% [markdown]
# **Reading.** Where the linear spring pulls (down to -28 kN) the Hertz wheel is in the air
# for a few milliseconds; the time without contact is about the same (24 ms against 20 ms
# of pulling), and so is the largest force (151 against 149 kN): at this speed lift-off is
# brief and the landings mild. Faster it grows (100 m/s: 28 losses, 117 ms in the air).

# %% [markdown]
# ## Lateral rail profiles: a standard spectrum on both tracks
#
# The discrete track's rails do not move laterally; each wheel's lateral spring is anchored
# at its rail's lateral profile. The paper's rails bend laterally in their modes. Both with
# the lateral and vertical profiles of the `german-low` spectrum (seed 1; the numbers depend
# on it).

# %%
lateral = discrete_study.track_models({"irregularity.spectrum": "german-low"})
discrete_study.lateral_table(lateral).round(3)

# %% [markdown]
# **Reading.** The car body moves laterally alike on both tracks (sway acceleration within
# 2 %, roll 7 %). The wheels' lateral forces agree within 5 % while every wheel is on the
# span; over the whole run the paper's are larger (42 against 30 kN), as its wheels leave the
# bridge onto the rigid exit, where its vertical forces jump.

# %% [markdown]
# ## Where the line ends: the track beyond it
#
# The line is 110 m long; the benchmark passage of 1.6 s runs every wheel off the
# end of the exit track after 1.02 s. By default the rails end on the track that goes on
# beyond, condensed statically (`track.rail_ends = "track"`), and the wheels ride it past
# the end, smooth there. The older variants put rigid ground beyond the line, with the rails
# hinged or clamped at its ends. Wheel loads (kN) before the first axle is 5 m from the end
# and after:

# %%
discrete_study.line_ends_table().round(1)

# %% [markdown]
# **Reading.** On rigid ground the wheels hit the line's end: the loads jump to twice the
# largest on the line and go tensile, a boundary of the model rather than of the track, and
# the run says it is not converged. On the condensed track they roll off as on the line.
# Is the default passage converged? The same run at half and a quarter of the step and with
# four times the rail elements (`ttbis_core.convergence`, command `converge`):

# %%
check = convergence.check_convergence(
    load_case("discrete", {"duration": 1.2 if session.test else 1.6})
)
print("\n".join(check.summary()))

# %% [markdown]
# ## The start: at rest, or moving on with the wheels
#
# The train starts in static equilibrium, but at speed: the static deflection under each
# wheel moves on with it. Started at rest (`track.start = "rest"`, as the paper's model
# starts), the rail has that deflection but not its velocity: a kick that rings the wheels
# on the track. The default start gives every DOF the velocity of the moving static
# solution. The first 20 ms with stiff pads (1.2e9 N/m), wheelset bounce acceleration
# (m/s^2) and wheel loads (kN):

# %%
starts = discrete_study.start_runs({"track.kp": 1.2e9})
discrete_study.start_table(starts).round(2)

# %%
discrete_plot.histories_plot(starts, ["wheelset0.4.bounce.acc", "contact0.4.right"])

# %% [markdown]
# **Reading.** The moving start halves the wheels' accelerations at the start. The kick was
# high-frequency content, and it was where the step's error peaked: with these pads the
# start at rest leaves the wheelsets' accelerations 0.60 % off at the default step (not
# converged), the moving start 0.10 % (`tests/test_moving_start.py`). On the bridge, far
# from the start, the two agree (peak contact force 127 993 against 127 986 N).

# %% [markdown]
# ## The vehicle's scheme: the undamped wheelset yaw
#
# On laterally rigid rails with spring contacts the wheelset yaw (42.6 Hz) has no damping:
# it rings through the run, and the average acceleration's period error drifts its phase.
# The vehicle's DOFs therefore step with Fox and Goodwin's `beta = 1/12`
# (`track.vehicle_scheme = "fox-goodwin"`, the default), whose period error is of fourth
# order; the line's stay at the average acceleration. Over 3 s, each scheme at the default
# step against a quarter of it:

# %%
schemes = discrete_study.scheme_runs(duration=3.0)
discrete_study.scheme_table(schemes)

# %%
discrete_plot.scheme_error_plot(discrete_study.scheme_errors(schemes))

# %% [markdown]
# **Reading.** With the average acceleration the yaw's error grows with the run (0.76 % of
# its peak by 3 s, and the run says it is not converged); with Fox and Goodwin's scheme it
# stays at 0.02 %, and the same step costs the same. The 8-car viaduct's 10 s passage is
# converged in every channel (0.11 %) where its lateral ones were 0.80 % off.

# %% [markdown]
# ## What we learned
#
# * For the car body and the girders the paper's track model is adequate: local track
#   flexibility adds well under a millimetre to the car body and takes a fraction of a
#   percent from the girders.
# * For wheel-rail and ballast forces it is not: the rigid approaches and the rail ending at
#   the abutments make the contact forces jump and go tensile at every bridge end, in the
#   paper's model from 40 m/s on (-7.7 kN; -162 kN at 300 km/h). With the track running on,
#   the forces stay compressive up to 300 km/h (6.9 kN at least, with this irregularity);
#   faster, the irregularity's metre-long waves excite the wheelsets on the track near their
#   resonance and unload them until they lift (the linear spring pulls to -28 kN at 90 m/s,
#   -62 kN at 100 m/s); the Hertz law with lift-off represents it (7 losses, 24 ms in the air
#   at 90 m/s).
# * The standard track spectra run on the discrete track too (laterally rigid rails): the car
#   body's lateral response is the paper model's within a few per cent, and so are the wheels'
#   lateral forces on the span; only the bridge ends differ.
# * Where the modelled line ends, the track must go on: a wheel that rolls onto rigid ground
#   beyond it meets an artificial step (loads from -143 to 280 kN in the stored history),
#   which the condensed track beyond the line removes (10 to 135 kN); the 1.6 s passage is
#   then converged to 0.2 % of every channel's peak at the default step and mesh.
# * The train must start moving with its static deflection: from rest its wheels are kicked
#   at t = 0, and with stiff pads that kick alone made the default step look unconverged.
# * The vehicle needs a scheme of its own: its undamped wheelset yaw drifts in phase with the
#   average acceleration (0.76 % over 3 s), not with Fox and Goodwin's (0.02 %).
# * The ballast force under the most loaded sleeper (42 kN at 300 km/h, 57 kN at 360 km/h) is
#   a result of its own, which the paper's smeared layers cannot give.
