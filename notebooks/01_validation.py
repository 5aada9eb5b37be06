# %% [markdown]
# # 01 Validation: moving force, sprung mass and two-axle rigid beam (paper Fig. 4-5)
#
# **Question.** Does the whole machinery that runs the 3-D train (the assembler, the moving
# contacts, the compiled RK4 integrator) give the right answer for the classic
# vehicle-bridge problems the paper validates against?
#
# **Model variant.** A single simply supported beam (2-D, no track, no irregularity), four sine
# modes, crossed by
# 1. a constant moving force (Fryba's closed form),
# 2. Biggs' one-axle sprung mass (paper's Fig. 4a), and
# 3. Yang & Wu's two-axle suspended rigid beam with bounce and pitch (Fig. 4b),
#
# and, beyond the paper, the 31-DOF car itself in its pitch plane (4) against an independent
# planar half car.
#
# The paper only says that its results and the literature's were "quite comparable", without
# numbers. We compare instead with **independent reference solutions** of the same equations
# (`ttbis_core.reference`: Fryba's closed form, and the vehicle-beam equations written out by
# hand and integrated with SciPy's DOP853 at a tolerance of 1e-10), and require the largest
# difference over the whole history to stay below 0.5 % of the peak.

# %%
# %matplotlib inline
import warnings

import numpy as np
import pandas as pd

import ttbis_core as tt
from ttbis_core import (
    figures,
    modes,
    notebook,
    plotting,
    reference,
    reference_pitch,
    report,
    studies,
    widgets,
)

session = notebook.setup()

# %% [markdown]
# ## Parameters
#
# From `data/moving_force.toml`, `data/biggs.toml` and `data/yang_wu.toml`. The beam and the
# vehicle masses are the paper's; the Yang & Wu suspension, its pitch inertia and the speed of
# the Biggs case are not stated in the paper (see the `source` of each value in the files).

# %%
cases = {name: tt.load_case(name) for name in ("moving-force", "biggs", "yang-wu")}
pd.concat(
    {name: plotting.parameter_table(sc, exclude=("case",)) for name, sc in cases.items()},
    names=["case"],
)

# %% [markdown]
# ## The two validation vehicles (paper's Fig. 4)

# %%
fig = plotting.schematics(
    [cases["biggs"], cases["yang-wu"]],
    titles=[
        "(a) one-axle vehicle: moving sprung mass (Biggs)",
        "(b) two-axle vehicle: suspended rigid beam (Yang & Wu)",
    ],
)
figures.save_figure(fig, "fig04_validation_models")

# %% [markdown]
# ## 1. Moving constant force against Fryba's closed form
#
# The closed form of each mode, forced while the force is on the span and free after it has
# left, summed over the same four modes.

# %%
mf_case = cases["moving-force"]
mf = tt.simulate(mf_case)
fryba = pd.DataFrame(
    {"bridge.mid": reference.fryba_midspan(mf_case, mf.frame.index.to_numpy())},
    index=mf.frame.index,
)
err_mf = plotting.deviation(mf, fryba, ["bridge.mid"])
assert (err_mf["relative_error"] < 0.005).all(), err_mf
err_mf

# %%
fig = plotting.histories(
    {"ttbis (RK4)": mf, "Fryba closed form": fryba},
    ["bridge.mid"],
    marks={"force leaves": mf_case.bridge.length / mf_case.speed},
    styles={"Fryba closed form": {"color": "k", "lw": 0.9}},
)

# %% [markdown]
# ### Dynamic amplification over the speed parameter
#
# The dynamic amplification factor is the peak midspan deflection over the static one,
# `P L^3 / (48 EI)`, plotted against the speed parameter `alpha = v / (2 f1 L)` (the ratio of
# the load's half-period of crossing to the beam's first period). We run 100 speeds,
# `alpha` = 0.01 to 1, each until one first-mode period after the force has left (the peak can
# come after the force has left at high `alpha`). With four modes the static deflection is
# 0.2 % below the exact one, so the factor tends to 0.998 at low speed in both solutions.

# %%
span = mf_case.bridge
f1 = modes.beam_frequency(span.EI, span.mu, span.length, 1)
alpha = np.linspace(0.01, 1.0, 100)
speeds = 2 * f1 * span.length * alpha
static = mf_case.vehicle.force * span.length**3 / (48 * span.EI)
ours_daf = (
    np.array(
        [
            tt.simulate(
                tt.load_case("moving-force", {"speed": v, "duration": span.length / v + 1 / f1}),
                history=False,
            ).peaks()["bridge.mid"]
            for v in speeds
        ]
    )
    / static
)
fryba_daf = reference.moving_force_amplification(mf_case, speeds, samples=20001)
daf_error = np.max(np.abs(ours_daf / fryba_daf - 1))
assert daf_error < 0.005, daf_error
pd.Series(
    {
        "f1 (Hz)": f1,
        "largest DAF, ours": ours_daf.max(),
        "at alpha": alpha[ours_daf.argmax()],
        "largest DAF, closed form": fryba_daf.max(),
        "largest relative difference": daf_error,
    }
)

# %%
fig = plotting.curves(
    alpha,
    {"ttbis (RK4)": ours_daf, "Fryba closed form (4 modes)": fryba_daf},
    "speed parameter  alpha = v / (2 f1 L)",
    "dynamic amplification factor",
    title="Moving constant force on Biggs' beam: peak over static midspan deflection",
)
figures.save_figure(fig, "fig05b_moving_force_daf")

# %% [markdown]
# ## 2. Biggs' sprung mass (paper's Fig. 5a)
#
# A mass on a spring riding the beam (massless wheel, undamped), against the hand-written
# equations integrated with DOP853 on the same output times.

# %%
biggs = tt.simulate(cases["biggs"])
biggs_ref = reference.sprung_mass(cases["biggs"])
err_biggs = plotting.deviation(
    biggs, biggs_ref, ["bridge.mid", "vehicle.bounce", "vehicle.bounce.acc"]
)
assert (err_biggs["relative_error"] < 0.005).all(), err_biggs
err_biggs

# %% [markdown]
# ## 3. Yang & Wu's two-axle rigid beam (paper's Fig. 5b)
#
# A rigid beam (bounce and pitch) on two suspensions 17.5 m apart. Pitch is positive nose up.

# %%
yw = tt.simulate(cases["yang-wu"])
yw_ref = reference.rigid_beam(cases["yang-wu"])
err_yw = plotting.deviation(
    yw, yw_ref, ["bridge.mid", "vehicle.bounce", "vehicle.pitch", "vehicle.bounce.acc"]
)
assert (err_yw["relative_error"] < 0.005).all(), err_yw
err_yw

# %%
fig = plotting.side_by_side(
    {
        "(a) one-axle vehicle (Biggs)": {"ttbis (RK4)": biggs, "reference (DOP853)": biggs_ref},
        "(b) two-axle vehicle (Yang & Wu)": {"ttbis (RK4)": yw, "reference (DOP853)": yw_ref},
    },
    ["bridge.mid", "vehicle.bounce", "vehicle.bounce.acc"],
)
figures.save_figure(fig, "fig05_validation")

# %% [markdown]
# ## 4. The 31-DOF car in its pitch plane against a planar half car
#
# With equal girders and smooth rails the 3-D car moves only in its vertical plane. The
# reference (`ttbis_core.reference_pitch`) is a planar half car written from its own
# equations (car body and bogies in bounce and pitch, wheelsets in bounce, on the modal beam,
# integrated with DOP853); it shares no code with the model. It checks the car-body and bogie
# pitch, which no 2-D case touches: the longitudinal suspension springs must not act in pitch
# (no body can surge), and the static loads' geometric stiffness must.

# %%
warnings.filterwarnings("ignore", category=tt.ContactLossWarning)  # at the bridge exit
right = tt.load_case("paper").bridge.right
plane = tt.load_case(
    "paper",
    {
        "with_track": False,
        "irregularity": False,
        "duration": 1.5,
        "bridge.left.EI": right.EI,
        "bridge.left.mu": right.mu,
    },
)
plane_run = tt.simulate(plane)
plane_ref = reference_pitch.half_car(plane)
pitch_columns = ["car0.pitch", "bogie0.1.pitch", "bogie0.2.pitch", "car0.bounce"]
err_plane = plotting.deviation(plane_run, plane_ref, pitch_columns)
assert (err_plane["relative_error"] < 1e-3).all(), err_plane
err_plane

# %%
fig = plotting.histories(
    {"ttbis (31 DOF, RK4)": plane_run, "planar half car (DOP853)": plane_ref},
    pitch_columns,
    ncols=2,
    styles={"planar half car (DOP853)": {"color": "k", "lw": 0.9}},
)
figures.save_figure(fig, "fig05d_pitch_plane")

# %% [markdown]
# ## Try it: Biggs' sprung mass at other speeds
#
# The slider sets the speed (m/s); the run lasts until the mass has crossed the beam plus
# 0.1 s. Each redraw runs both our model and the reference solution (the reference takes about
# a second, longer at low speed); the largest difference is printed in each panel.

# %%
biggs_length = cases["biggs"].bridge.length
biggs_columns = ["bridge.mid", "vehicle.bounce", "vehicle.bounce.acc"]
panel = widgets.Panel(
    "biggs",
    [widgets.slider("speed", cases["biggs"].speed, 10.0, 100.0, 0.5, description="speed (m/s)")],
    compute=lambda sc: studies.reference_solution_pair(sc, reference.sprung_mass),
    draw=lambda runs: plotting.versus_reference(runs, biggs_columns),
    peaks=biggs_columns,
    transforms={"speed": lambda v: {"speed": v, "duration": biggs_length / v + 0.1}},
)
panel

# %% [markdown]
# The same plot, without a kernel, at 60 m/s (216 km/h):

# %%
fast = {"speed": 60.0, "duration": biggs_length / 60.0 + 0.1}
runs = studies.reference_solution_pair(tt.load_case("biggs", fast), reference.sprung_mass)
fig = plotting.versus_reference(runs, biggs_columns)
figures.save_figure(fig, "fig05c_sprung_mass_60ms")

# %% [markdown]
# ## Paper vs ours
#
# The paper quotes no numbers for these cases' results ("quite comparable"), only their
# inputs. First the inputs it quotes against those we use:

# %%
b, y = cases["biggs"], cases["yang-wu"]
inputs = report.compare(
    [
        ("Biggs: E", 2.87e9, b.bridge.EI / 2.9, "Pa", ""),
        ("Biggs: mu", 2303.0, b.bridge.mu, "kg/m", ""),
        ("Biggs: M_v", 5750.0, b.vehicle.mass, "kg", ""),
        ("Biggs: k_v", 1595e3, b.vehicle.k, "N/m", ""),
        (
            "Yang & Wu: E",
            2.943e9,
            y.bridge.EI / 8.65,
            "Pa",
            "paper misprint: 29.43 GPa in the original",
        ),
        ("Yang & Wu: mu", 36000.0, y.bridge.mu, "kg/m", ""),
        ("Yang & Wu: M_v", 540000.0, y.vehicle.mass, "kg", ""),
        ("Yang & Wu: d", 17.5, y.vehicle.axle_spacing, "m", ""),
        ("Yang & Wu: v", 27.78, y.speed, "m/s", ""),
    ]
)
inputs["difference_%"] = inputs["difference_%"].round(6) + 0.0  # no rounding noise in the table
notebook.table(inputs)

# %% [markdown]
# With the printed 2.943 GPa the Yang & Wu beam would be ten times more flexible than in the
# original example (its frequencies lower by a factor of about 3.2); we use the original
# 29.43 GPa. Then our peaks against the independent reference solutions (the
# `reference` column takes the place of the paper's):

# %%
rows = [("moving force: largest DAF", fryba_daf.max(), ours_daf.max(), "-", "same equations")]
for name, ours, ref, columns in (
    ("moving force", mf, fryba, ["bridge.mid"]),
    ("Biggs", biggs, biggs_ref, biggs_columns),
    (
        "Yang & Wu",
        yw,
        yw_ref,
        ["bridge.mid", "vehicle.bounce", "vehicle.pitch", "vehicle.bounce.acc"],
    ),
):
    peaks = plotting.peak_table({"ours": ours.frame, "ref": ref}, columns)
    rows += [
        (
            f"{name}: peak {c}",
            peaks.loc["ref", c],
            peaks.loc["ours", c],
            plotting.unit(c, ours),
            "same equations",
        )
        for c in columns
    ]
results = report.compare(rows).rename(columns={"paper": "reference"})
assert results["difference_%"].abs().max() < 0.5
notebook.table(results)

# %% [markdown]
# ## What we learned
#
# - The full machinery reproduces all three validation cases: the largest difference of any
#   history from the independent solution is far below the 0.5 % we require (see the tables
#   above), for the beam as for the vehicles, displacements and accelerations alike.
# - The moving force's dynamic amplification follows Fryba's closed form over the whole speed
#   range, including the free vibration after the force has left.
# - The paper's printed modulus for the Yang & Wu beam (2.943 GPa) is a misprint of the
#   original 29.43 GPa; its suspension and pitch inertia are not stated, so our Yang & Wu
#   vehicle is that of the literature, not necessarily the paper's.
# - The 31-DOF car in its pitch plane agrees with the independent planar half car to better
#   than 1e-3 of each peak (car-body and bogie pitch, bounce): the longitudinal springs add no
#   pitch stiffness and the static loads' geometric stiffness is there. Before that correction
#   the bogie pitch differed by about 50 %.
# - These checks test the moving contacts, the modal beam, the integrator and the car's
#   vertical plane; the track layers and the car's lateral matrices are checked in the other
#   notebooks and the test suite (the 31-DOF matrices entry by entry against a Lagrange
#   derivation with sympy).
