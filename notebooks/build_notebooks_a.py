"""Write notebooks 00-03 from the cell lists below.

Usage (from the repository root)::

    python notebooks/build_notebooks_a.py            # write the notebooks, no outputs
    python notebooks/build_notebooks_a.py --execute  # also run them (regenerates figures)

The notebooks are stored without outputs and without widget state; their numbers are
guarded by the regression tests (tests/test_regression_studies.py).
"""

# ruff: noqa: E501  (the cells are notebook code, where long lines are allowed)
from __future__ import annotations

from nbbuild import checked, code, main, md


def setup(modules, numpy=True, warn=False):
    """The set-up cell: imports (only those the notebook uses) and the session."""
    lines = ["%matplotlib inline"]
    if warn:
        lines += ["import warnings", ""]
    lines += (["import numpy as np"] if numpy else []) + ["import pandas as pd", ""]
    names = ", ".join(sorted(modules))
    line = f"from ttbis_core import {names}"
    if len(line) > 100:  # wrapped as ruff's isort would
        line = "from ttbis_core import (\n" + "".join(f"    {m},\n" for m in sorted(modules)) + ")"
    lines += ["import ttbis_core as tt", line, ""]
    lines += ["session = notebook.setup()"]
    return "\n".join(lines)


COMMON = {"figures", "notebook", "plotting", "report"}


CONTACT_LOSS = """\
**About the warning.** When a wheel leaves the bridge it meets the end of the simply
supported rail at `x = L`, where the rail's slope jumps (the approaches are rigid). The
linear wheel-rail spring then goes briefly tensile: a real wheel would lift off for an
instant, which the linear contact does not represent. This dominates the peaks of the
contact forces (which these studies do not use); the car body, behind two suspension
stages, and the bridge beams hardly feel it. We have seen the warning once; the cell
below silences it for the rest of the notebook."""


# --------------------------------------------------------------------------- 00 index
INDEX = [
    md("""
# ttbis: a high-speed car, a ballasted track and a bridge

These notebooks reproduce, one study per notebook, the numerical studies of the paper
*Realistic Modelling for Analysis of Train-Structure and Ballasted-Track Interaction for
High-Speed Trains*: a 31-degree-of-freedom three-dimensional high-speed car crossing a
ballasted track laid on two simply supported bridge beams, one under each rail.

Every notebook starts with its question, the model variant and the parameters it uses,
runs at the paper's resolution, has an interactive panel for the study's parameters
followed by static figures (so it reads well without a kernel), and ends with a table of
the numbers the paper quotes next to ours and with what we learned.

**This notebook** answers: *what exactly is modelled, how are its results labelled, and how
are the notebooks used?* Model variant: the paper's reference case (`data/paper.toml`), with
and without track.
"""),
    code(setup(COMMON, numpy=False)),
    code("""
sc = tt.load_case("paper")
plotting.parameter_table(sc, ["speed", "duration", "dt", "method", "with_track", "bridge.length", "bridge.modes", "vehicle.cars"])
"""),
    md("""
## The model in one picture

The drawing is made from the reference case's parameters: the positions of the axles,
bogies and springs along the track and across it are the model's; the heights are
schematic (the real suspension gaps are a few centimetres). With track (**TTBIS**), each rail
is an Euler-Bernoulli beam on rail pads, half sleepers and ballast, which rest through a
subgrade layer on that rail's own bridge beam. The pads, ballast and subgrade are
spring-damper layers; the sleepers and ballast are distributed masses (point values divided
by the sleeper spacing). Rails, sleepers, ballast and bridge beams share the span's sine
modes, and all end at the bridge ends: the approaches are rigid. The wheels touch the rails
through a linearised Hertz spring.
"""),
    code("""
fig = plotting.schematic(sc)
figures.save_figure(fig, "fig01_model");
"""),
    md("""
Without track (**TBI**) the rail is fixed to the bridge beam: one beam per side, whose
rigidity and mass are the bridge beam's plus the rail's.
"""),
    code("""
plotting.schematic(tt.load_case("paper", {"with_track": False}));
"""),
    md("""
## Degrees of freedom

Each car has 31: the car body and the two bogies bounce, sway, roll, pitch and yaw (5 each),
the four wheelsets bounce, sway, roll and yaw (4 each; a wheelset's pitch is its rolling).
The structure adds one coordinate per sine mode and layer: with track four layers (rail,
sleepers, ballast, bridge beam) on each side, without track one beam on each side.
"""),
    code("""
variants = {
    "TTBIS, 1 car": sc,
    "TBI, 1 car": tt.load_case("paper", {"with_track": False}),
    "TTBIS, 5 cars": tt.load_case("paper", {"cars": 5}),
}
systems = {name: tt.assemble(v) for name, v in variants.items()}
dofs = pd.DataFrame(
    {name: {"all": s.n, "structure": s.n_structure, "vehicle": s.n - s.n_structure} for name, s in systems.items()}
).T
dofs
"""),
    code("""
one_car = systems["TTBIS, 1 car"]
body_dofs = pd.Series(one_car.names[one_car.n_structure:]).str.rsplit(".", n=1, expand=True)
body_dofs.groupby(0, sort=False)[1].agg([", ".join, "count"]).rename(columns={"join": "DOFs"}).rename_axis("body")
"""),
    md("""
## Units, sign conventions and output names

- SI units throughout: m, s, kg, N, rad.
- Axes: **x** forward along the track in the direction of travel, **y** to the right,
  **z** downward. Vertical displacements are positive **downward**: a positive car-body
  bounce is the car body sinking, a positive bridge midpoint value is a deflection.
- Rotations: **roll** about x (positive: right side down), **pitch** about y (positive: nose
  up), **yaw** about z (positive: nose to the right).
- Vehicle DOFs are measured from the vehicle's **static equilibrium** on rigid track;
  structure DOFs from the unloaded structure. The train starts at rest in that equilibrium
  with its first axle at the bridge entrance.
- Output columns: `car0.bounce`, `car0.sway`, `car0.roll`, `car0.pitch`, `car0.yaw`, the same
  for `bogie0.1`, `bogie0.2` and (without pitch) `wheelset0.1` ... `wheelset0.4`; a suffix
  `.acc` is the acceleration. `bridge.right.mid`, `bridge.left.mid` are the bridge
  midpoints, `rail.right.mid`, `rail.left.mid` the rails' (with track), `contact0.n.right`
  the wheel-rail forces (compression positive).
- `Result.frame` holds the histories (every `output_every`-th step); `Result.peaks()` the
  largest absolute value of each output over **every** step.
"""),
    md("""
## Parameters and how to vary them

The parameters live in `data/*.toml`. Every number carries its unit and its provenance:
**paper** (stated in the paper's text), **published** (from a named source) or
**reconstructed** (derived or chosen by us, with the derivation written next to it). The
paper's Tables 1 (train), 3 (track) and 4 (time steps) are missing from our copy, so many
values are published or reconstructed: our results can differ from the paper's for that
reason alone, and the notebooks say where. Any parameter can be changed by name:
"""),
    code("""
names = tt.override_names(sc)
print(len(names), "names, for example:", ", ".join(n for n in names if n in ("speed", "with_track", "bridge.length", "bridge.EI", "track.kp", "track.kb", "cars", "seed")))
tt.load_case("paper", {"speed": 50.0, "track.kp": 1.2e7}).track.kp
"""),
    md("""
## How to use the interactive panels

Each study has a panel: one or more sliders, a text block and a figure.

- A passage is computed when you **release** a slider, not while you drag it; you can also
  type a value into the slider's readout and press Enter.
- Results are **cached** per setting: going back to a setting redraws at once.
- The text block prints the case, the overrides of the current setting, the peaks of a few
  outputs, the time the redraw took and a redraw counter; the same numbers come out of
  `tt.simulate(tt.load_case(case, overrides))`.
- One passage of the reference case takes well under a second; panels that compare two
  models run two passages.
- Panels need a running kernel (for example `jupyter lab notebooks/`). Each panel is
  followed by static figures made with the same plotting function, saved in `figures/`.
"""),
    md("""
## The studies

| notebook | paper | question |
|---|---|---|
| [01 validation](01_validation.ipynb) | Fig. 4-5 | Does the machinery reproduce a moving force, Biggs' sprung mass and Yang & Wu's two-axle vehicle? |
| [02 time step](02_time_step.ipynb) | Fig. 8-9, Table 4 | Which time step does the RK4 integration need, and is the paper's 0.01 s enough? |
| [03 TBI vs TTBIS](03_tbi_vs_ttbis.ipynb) | Fig. 10-13, Table 5 | What changes at 300 km/h when the ballasted track is modelled? |
| [04 speed sweep](04_speed_sweep.ipynb) | Fig. 14-16 | How do the peaks vary with speed from 2 to 150 m/s; where are the critical speeds? |
| [05 bridge length](05_bridge_length.ipynb) | Fig. 17-21 | How does the span change the responses? |
| [06 track stiffness](06_track_stiffness.ipynb) | Fig. 22-23 | What do softer or stiffer rail pads and ballast do? |
| [07 multiple wagons](07_multiple_wagons.ipynb) | Fig. 24-26 | How do several identical cars interact with the bridge? |
"""),
    md("""
## Paper vs ours

The model's size and geometry, as the paper states them.
"""),
    checked("""
car = sc.vehicle.car
d = 2 * (car.bogie_semi_spacing + car.axle_semi_spacing)
five = systems["TTBIS, 5 cars"]
table = report.compare([
    ("DOFs per car", 31, one_car.n - one_car.n_structure, "-", ""),
    ("extra DOFs per added car", 31, (five.n - five.n_structure - dofs.loc["TTBIS, 1 car", "vehicle"]) / 4, "-", ""),
    ("modes per beam", 4, sc.bridge.modes, "-", ""),
    ("first to last axle of a car, d", 20.0, d, "m", "l_b = 8.75 m, l_w = 1.25 m fit the paper's sums"),
    ("gap between the wheels of successive cars", 5.16, sc.vehicle.gap, "m", ""),
    ("car-centre spacing", 25.16, d + sc.vehicle.gap, "m", ""),
])
table["difference_%"] = table["difference_%"].round(6) + 0.0  # no rounding noise in the printout
report.show(table)
"""),
    md("""
## What we learned

- The model is the paper's: 31 DOFs per car, four sine modes per beam and layer, the car's
  geometry from the paper's own sums (20 m first to last axle, 25.16 m between car centres).
- With track the structure has four layers per side (rail, sleepers, ballast, bridge beam),
  without track one; the structure's size does not depend on the number of cars.
- Vertical quantities are positive downward and vehicle DOFs start from static equilibrium:
  a car-body bounce of 0.02 m means the car body is 2 cm below its position at rest on rigid
  track.
- Many parameters are published or reconstructed, not the paper's (its tables are missing
  from our copy); every notebook's final table says where this matters.
"""),
]


# --------------------------------------------------------------------------- 01 validation
VALIDATION = [
    md("""
# 01 Validation: moving force, sprung mass and two-axle rigid beam (paper Fig. 4-5)

**Question.** Does the whole machinery that runs the 3-D train (the assembler, the moving
contacts, the compiled RK4 integrator) give the right answer for the classic
vehicle-bridge problems the paper validates against?

**Model variant.** A single simply supported beam (2-D, no track, no irregularity), four sine
modes, crossed by
1. a constant moving force (Fryba's closed form),
2. Biggs' one-axle sprung mass (paper's Fig. 4a), and
3. Yang & Wu's two-axle suspended rigid beam with bounce and pitch (Fig. 4b),

and, beyond the paper, the 31-DOF car itself in its pitch plane (4) against an independent
planar half car.

The paper only says that its results and the literature's were "quite comparable", without
numbers. We compare instead with **independent reference solutions** of the same equations
(`ttbis_core.reference`: Fryba's closed form, and the vehicle-beam equations written out by
hand and integrated with SciPy's DOP853 at a tolerance of 1e-10), and require the largest
difference over the whole history to stay below 0.5 % of the peak.
"""),
    code(setup(COMMON | {"modes", "reference", "reference_pitch", "widgets"}, warn=True)),
    md("""
## Parameters

From `data/moving_force.toml`, `data/biggs.toml` and `data/yang_wu.toml`. The beam and the
vehicle masses are the paper's; the Yang & Wu suspension, its pitch inertia and the speed of
the Biggs case are not stated in the paper (see the `source` of each value in the files).
"""),
    code("""
cases = {name: tt.load_case(name) for name in ("moving-force", "biggs", "yang-wu")}
pd.concat({name: plotting.parameter_table(sc, exclude=("case",)) for name, sc in cases.items()}, names=["case"])
"""),
    md("""
## The two validation vehicles (paper's Fig. 4)
"""),
    code("""
fig = plotting.schematics(
    [cases["biggs"], cases["yang-wu"]],
    titles=["(a) one-axle vehicle: moving sprung mass (Biggs)", "(b) two-axle vehicle: suspended rigid beam (Yang & Wu)"],
)
figures.save_figure(fig, "fig04_validation_models");
"""),
    md("""
## 1. Moving constant force against Fryba's closed form

The closed form of each mode, forced while the force is on the span and free after it has
left, summed over the same four modes.
"""),
    code("""
mf_case = cases["moving-force"]
mf = tt.simulate(mf_case)
fryba = pd.DataFrame({"bridge.mid": reference.fryba_midspan(mf_case, mf.frame.index.to_numpy())}, index=mf.frame.index)
err_mf = plotting.deviation(mf, fryba, ["bridge.mid"])
assert (err_mf["relative_error"] < 0.005).all(), err_mf
err_mf
"""),
    code("""
plotting.histories(
    {"ttbis (RK4)": mf, "Fryba closed form": fryba},
    ["bridge.mid"],
    marks={"force leaves": mf_case.bridge.length / mf_case.speed},
    styles={"Fryba closed form": {"color": "k", "lw": 0.9}},
);
"""),
    md("""
### Dynamic amplification over the speed parameter

The dynamic amplification factor is the peak midspan deflection over the static one,
`P L^3 / (48 EI)`, plotted against the speed parameter `alpha = v / (2 f1 L)` (the ratio of
the load's half-period of crossing to the beam's first period). We run 100 speeds,
`alpha` = 0.01 to 1, each until one first-mode period after the force has left (the peak can
come after the force has left at high `alpha`). With four modes the static deflection is
0.2 % below the exact one, so the factor tends to 0.998 at low speed in both solutions.
"""),
    code("""
span = mf_case.bridge
f1 = modes.beam_frequency(span.EI, span.mu, span.length, 1)
alpha = np.linspace(0.01, 1.0, 100)
speeds = 2 * f1 * span.length * alpha
static = mf_case.vehicle.force * span.length**3 / (48 * span.EI)
ours_daf = np.array([
    tt.simulate(tt.load_case("moving-force", {"speed": v, "duration": span.length / v + 1 / f1}), history=False).peaks()["bridge.mid"]
    for v in speeds
]) / static
fryba_daf = reference.moving_force_amplification(mf_case, speeds, samples=20001)
daf_error = np.max(np.abs(ours_daf / fryba_daf - 1))
assert daf_error < 0.005, daf_error
pd.Series({"f1 (Hz)": f1, "largest DAF, ours": ours_daf.max(), "at alpha": alpha[ours_daf.argmax()],
           "largest DAF, closed form": fryba_daf.max(), "largest relative difference": daf_error})
"""),
    code("""
fig = plotting.curves(
    alpha, {"ttbis (RK4)": ours_daf, "Fryba closed form (4 modes)": fryba_daf},
    "speed parameter  alpha = v / (2 f1 L)", "dynamic amplification factor",
    title="Moving constant force on Biggs' beam: peak over static midspan deflection",
)
figures.save_figure(fig, "fig05b_moving_force_daf");
"""),
    md("""
## 2. Biggs' sprung mass (paper's Fig. 5a)

A mass on a spring riding the beam (massless wheel, undamped), against the hand-written
equations integrated with DOP853 on the same output times.
"""),
    code("""
biggs = tt.simulate(cases["biggs"])
biggs_ref = reference.sprung_mass(cases["biggs"])
err_biggs = plotting.deviation(biggs, biggs_ref, ["bridge.mid", "vehicle.bounce", "vehicle.bounce.acc"])
assert (err_biggs["relative_error"] < 0.005).all(), err_biggs
err_biggs
"""),
    md("""
## 3. Yang & Wu's two-axle rigid beam (paper's Fig. 5b)

A rigid beam (bounce and pitch) on two suspensions 17.5 m apart. Pitch is positive nose up.
"""),
    code("""
yw = tt.simulate(cases["yang-wu"])
yw_ref = reference.rigid_beam(cases["yang-wu"])
err_yw = plotting.deviation(yw, yw_ref, ["bridge.mid", "vehicle.bounce", "vehicle.pitch", "vehicle.bounce.acc"])
assert (err_yw["relative_error"] < 0.005).all(), err_yw
err_yw
"""),
    code("""
fig = plotting.side_by_side(
    {
        "(a) one-axle vehicle (Biggs)": {"ttbis (RK4)": biggs, "reference (DOP853)": biggs_ref},
        "(b) two-axle vehicle (Yang & Wu)": {"ttbis (RK4)": yw, "reference (DOP853)": yw_ref},
    },
    ["bridge.mid", "vehicle.bounce", "vehicle.bounce.acc"],
)
figures.save_figure(fig, "fig05_validation");
"""),
    md("""
## 4. The 31-DOF car in its pitch plane against a planar half car

With equal girders and smooth rails the 3-D car moves only in its vertical plane. The
reference (`ttbis_core.reference_pitch`) is a planar half car written from its own
equations (car body and bogies in bounce and pitch, wheelsets in bounce, on the modal beam,
integrated with DOP853); it shares no code with the model. It checks the car-body and bogie
pitch, which no 2-D case touches: the longitudinal suspension springs must not act in pitch
(no body can surge), and the static loads' geometric stiffness must.
"""),
    code("""
warnings.filterwarnings("ignore", category=tt.ContactLossWarning)  # at the bridge exit
right = tt.load_case("paper").bridge.right
plane = tt.load_case("paper", {"with_track": False, "irregularity": False, "duration": 1.5,
                               "bridge.left.EI": right.EI, "bridge.left.mu": right.mu})
plane_run = tt.simulate(plane)
plane_ref = reference_pitch.half_car(plane)
pitch_columns = ["car0.pitch", "bogie0.1.pitch", "bogie0.2.pitch", "car0.bounce"]
err_plane = plotting.deviation(plane_run, plane_ref, pitch_columns)
assert (err_plane["relative_error"] < 1e-3).all(), err_plane
err_plane
"""),
    code("""
fig = plotting.histories({"ttbis (31 DOF, RK4)": plane_run, "planar half car (DOP853)": plane_ref},
                         pitch_columns, ncols=2, styles={"planar half car (DOP853)": {"color": "k", "lw": 0.9}})
figures.save_figure(fig, "fig05d_pitch_plane");
"""),
    md("""
## Try it: Biggs' sprung mass at other speeds

The slider sets the speed (m/s); the run lasts until the mass has crossed the beam plus
0.1 s. Each redraw runs both our model and the reference solution (the reference takes about
a second, longer at low speed); the largest difference is printed in each panel.
"""),
    code("""
biggs_length = cases["biggs"].bridge.length
biggs_columns = ["bridge.mid", "vehicle.bounce", "vehicle.bounce.acc"]
biggs_plot = plotting.versus_reference(reference.sprung_mass, biggs_columns)
panel = widgets.Panel(
    "biggs",
    [widgets.slider("speed", cases["biggs"].speed, 10.0, 100.0, 0.5, description="speed (m/s)")],
    plot=biggs_plot,
    peaks=biggs_columns,
    transforms={"speed": lambda v: {"speed": v, "duration": biggs_length / v + 0.1}},
)
panel
"""),
    md("""
The same plot, without a kernel, at 60 m/s (216 km/h):
"""),
    code("""
fast = {"speed": 60.0, "duration": biggs_length / 60.0 + 0.1}
fig = biggs_plot(widgets.cached_simulate(tt.load_case("biggs", fast)), fast)
figures.save_figure(fig, "fig05c_sprung_mass_60ms");
"""),
    md("""
## Paper vs ours

The paper quotes no numbers for these cases' results ("quite comparable"), only their
inputs. First the inputs it quotes against those we use:
"""),
    checked("""
b, y = cases["biggs"], cases["yang-wu"]
inputs = report.compare([
    ("Biggs: E", 2.87e9, b.bridge.EI / 2.9, "Pa", ""),
    ("Biggs: mu", 2303.0, b.bridge.mu, "kg/m", ""),
    ("Biggs: M_v", 5750.0, b.vehicle.mass, "kg", ""),
    ("Biggs: k_v", 1595e3, b.vehicle.k, "N/m", ""),
    ("Yang & Wu: E", 2.943e9, y.bridge.EI / 8.65, "Pa", "paper misprint: 29.43 GPa in the original"),
    ("Yang & Wu: mu", 36000.0, y.bridge.mu, "kg/m", ""),
    ("Yang & Wu: M_v", 540000.0, y.vehicle.mass, "kg", ""),
    ("Yang & Wu: d", 17.5, y.vehicle.axle_spacing, "m", ""),
    ("Yang & Wu: v", 27.78, y.speed, "m/s", ""),
])
inputs["difference_%"] = inputs["difference_%"].round(6) + 0.0  # no rounding noise in the printout
report.show(inputs)
"""),
    md("""
With the printed 2.943 GPa the Yang & Wu beam would be ten times more flexible than in the
original example (its frequencies lower by a factor of about 3.2); we use the original
29.43 GPa. Then our peaks against the independent reference solutions (the
`reference` column takes the place of the paper's):
"""),
    code("""
rows = [("moving force: largest DAF", fryba_daf.max(), ours_daf.max(), "-", "same equations")]
for name, ours, ref, columns in (
    ("moving force", mf, fryba, ["bridge.mid"]),
    ("Biggs", biggs, biggs_ref, biggs_columns),
    ("Yang & Wu", yw, yw_ref, ["bridge.mid", "vehicle.bounce", "vehicle.pitch", "vehicle.bounce.acc"]),
):
    peaks = plotting.peak_table({"ours": ours.frame, "ref": ref}, columns)
    rows += [(f"{name}: peak {c}", peaks.loc["ref", c], peaks.loc["ours", c], plotting.unit(c), "same equations") for c in columns]
results = report.compare(rows).rename(columns={"paper": "reference"})
assert results["difference_%"].abs().max() < 0.5
report.show(results)
"""),
    md("""
## What we learned

- The full machinery reproduces all three validation cases: the largest difference of any
  history from the independent solution is far below the 0.5 % we require (see the tables
  above), for the beam as for the vehicles, displacements and accelerations alike.
- The moving force's dynamic amplification follows Fryba's closed form over the whole speed
  range, including the free vibration after the force has left.
- The paper's printed modulus for the Yang & Wu beam (2.943 GPa) is a misprint of the
  original 29.43 GPa; its suspension and pitch inertia are not stated, so our Yang & Wu
  vehicle is that of the literature, not necessarily the paper's.
- The 31-DOF car in its pitch plane agrees with the independent planar half car to better
  than 1e-3 of each peak (car-body and bogie pitch, bounce): the longitudinal springs add no
  pitch stiffness and the static loads' geometric stiffness is there. Before that correction
  the bogie pitch differed by about 50 %.
- These checks test the moving contacts, the modal beam, the integrator and the car's
  vertical plane; the track layers and the car's lateral matrices are checked in the other
  notebooks and the test suite (the 31-DOF matrices entry by entry against a Lagrange
  derivation with sympy).
"""),
]


# --------------------------------------------------------------------------- 02 time step
TIME_STEP = [
    md("""
# 02 The time step (paper Fig. 8-9 and Table 4)

**Question.** Which time step `dt` does the fourth-order Runge-Kutta (RK4) integration of the
coupled train-track-bridge system need? The paper states that `dt = 1e-2 s` is sufficient
and that smaller steps leave the results unchanged; its Table 4 of time steps is missing
from our copy.

**Model variant.** The paper's reference case with track (TTBIS): one car on the 50 m bridge,
at 50 km/h (Fig. 8) and 300 km/h (Fig. 9), 10 s of analysis, with the seeded random
irregularity. We look at the car-body bounce displacement and acceleration and the right
bridge midpoint, for several `dt`; at RK4's stability limit; and at the paper's `1e-2 s`.
"""),
    code(setup(COMMON | {"widgets"}, warn=True)),
    code("""
sc = tt.load_case("paper")
plotting.parameter_table(sc, ["speed", "duration", "dt", "method", "output_every", "with_track", "track.", "contact.", "irregularity.seed"])
"""),
    md("""
## RK4's stability limit

RK4 is only conditionally stable: `dt` times every eigenvalue of the system must lie in its
stability region, so the largest stable `dt` is set by the **highest** eigenfrequency of the
linearised system (over the positions the train takes). `ttbis` computes it before a run
and refuses a larger `dt`. The variants below show what sets it.
"""),
    code("""
stiff = {
    "TTBIS (reference case)": {},
    "TBI (no track)": {"with_track": False},
    "TTBIS, pads 0.1 k_p": {"track.kp": 0.1 * sc.track.kp},
    "TTBIS, pads 10 k_p": {"track.kp": 10 * sc.track.kp},
    "TTBIS, contact 1.2e8 N/m": {"contact.stiffness": 1.2e8},
    "TBI, contact 1.2e8 N/m": {"with_track": False, "contact.stiffness": 1.2e8},
}
limits = plotting.stability_table({name: tt.load_case("paper", ov) for name, ov in stiff.items()})
limits
"""),
    md("""
With this track the limit is about `1e-3 s`. It is set by the track itself (a half sleeper
between a stiff pad and the ballast, coupled to the rail and the wheels, vibrates at a few
hundred hertz) and, without track, by the wheels on the linearised Hertz contact (about
1.2e9 N/m). To be stable at `1e-2 s`, RK4 needs every mode of the model below about 44 Hz:
none of the variants above gets there, not even a contact ten times softer without track. So at
`dt = 1e-2 s` the paper cannot have integrated this model with classical RK4: it must have
used a much softer contact and track, or another (implicit) scheme. This is what `ttbis`
says when asked:
"""),
    code("""
try:
    tt.simulate(tt.load_case("paper", {"dt": 1e-2}))
except tt.UnstableTimeStepError as err:
    print(f"{type(err).__name__}: {err}")
"""),
    md("""
## Time histories for several `dt` (paper's Fig. 8 and 9)

Histories stored every millisecond (or every step for the coarser steps); the last `dt` is
the stability limit itself.
"""),
    code("""
columns = ["car0.bounce", "car0.bounce.acc", "bridge.right.mid"]
limit = limits.loc["TTBIS (reference case)", "RK4 limit (s)"]
dts = [1e-4, 2.5e-4, 5e-4, 9e-4, limit]


def at(speed, dt, **more):
    every = max(1, round(1e-3 / dt))
    return widgets.cached_simulate(tt.load_case("paper", {"speed": speed, "dt": dt, "output_every": every, **more}))


slow, fast = 50 / 3.6, sc.speed
names = {dt: f"dt = {dt:.3g} s" + (" (RK4 limit)" if dt == limit else "") for dt in dts}
runs_slow = {names[dt]: at(slow, dt) for dt in dts}
fig = plotting.histories(runs_slow, columns, title="50 km/h: the curves of all time steps coincide")
figures.save_figure(fig, "fig08_time_step_50kmh");
"""),
    code("""
runs_fast = {names[dt]: at(fast, dt) for dt in dts}
fig = plotting.histories(runs_fast, columns, tmax=3.0, title="300 km/h: the curves of all time steps coincide",
                         marks={"last axle leaves": plotting.crossing_time(sc)})
figures.save_figure(fig, "fig09_time_step_300kmh");
"""),
    md(CONTACT_LOSS),
    code("""
warnings.filterwarnings("ignore", category=tt.ContactLossWarning)
"""),
    md("""
## Our Table 4: time step, run time and error

Errors against a run at `dt = 2.5e-5 s` (four times finer than the finest below), as the
largest difference of the history from the reference's (`error`) and the difference of the
peaks over every step (`peak error`), both as a fraction of the reference peak. The run times
are those of this machine and vary from run to run (the first Newmark run includes compiling
it). The last rows use the Newmark (average acceleration) scheme, which is unconditionally
stable, at `5e-3 s` and at the paper's `1e-2 s`.
"""),
    code("""
reference_runs = {speed: at(speed, 2.5e-5, output_every=4) for speed in (slow, fast)}
tables = {}
for name, speed, runs in (("50 km/h", slow, runs_slow), ("300 km/h", fast, runs_fast)):
    newmark = {f"newmark dt = {dt:.3g} s": at(speed, dt, method="newmark") for dt in (5e-3, 1e-2)}
    tables[name] = plotting.run_table({**runs, **newmark}, reference_runs[speed], columns)
table4 = pd.concat(tables)
table4.style.format({"dt_s": "{:.3g}", "run_time_s": "{:.2f}", **{c: "{:.1e}" for c in table4.columns if "error" in c}})
"""),
    md("""
## Convergence order

For time steps that divide 1 ms the histories are compared at the same instants, so the
error is the integrator's alone. RK4 is fourth-order: halving `dt` divides the error by 16.
Every output shows it, down to errors a billion times smaller than the displacements; the
car-body acceleration is the output that needs the finest step.
"""),
    code("""
conv_dts = np.array([5e-4, 2.5e-4, 2e-4, 1.25e-4, 1e-4])
errors = {}
for name, speed in (("50 km/h", slow), ("300 km/h", fast)):
    dev = {dt: plotting.deviation(at(speed, dt), reference_runs[speed], columns) for dt in conv_dts}
    for c in columns:
        errors[f"{plotting.label(c).rsplit(' (', 1)[0]}, {name}"] = np.array([dev[dt].loc[c, "relative_error"] for dt in conv_dts])
orders = pd.Series({name: plotting.fit_order(conv_dts, e) for name, e in errors.items()}, name="fitted order")
assert (orders > 3.5).all(), orders
orders.to_frame()
"""),
    code("""
fig = plotting.convergence(conv_dts, errors, title="RK4 error against the time step (reference dt = 2.5e-5 s)")
figures.save_figure(fig, "fig09b_convergence");
"""),
    md("""
## What the paper's `1e-2 s` gives with an implicit scheme

The same passage with Newmark's average-acceleration scheme at `1e-2 s` against RK4 at
`1e-4 s`. The curves nearly coincide: the displacements are within about 1 % of their peaks
and the car-body acceleration within a few per cent (Table 4 above). The car body and the
bridge respond at a few hertz, which a step of `1e-2 s` resolves; the stiff track and contact
modes that limit RK4 carry little of these outputs. So the paper's statement holds for an
implicit scheme, not for the RK4 it names.
"""),
    code("""
fig = plotting.histories({"RK4, dt = 1e-4 s": runs_fast["dt = 0.0001 s"], "Newmark, dt = 1e-2 s": at(fast, 1e-2, method="newmark")},
                         columns, tmax=3.0, title="300 km/h")
figures.save_figure(fig, "fig09d_newmark_1e-2");
"""),
    md("""
## Try it: time step and speed

The panel runs the reference case at the slider's `dt` and speed (m/s) and draws it against
the same passage at `dt = 1e-4 s`; the largest difference relative to the peak is printed in
each panel. The `dt` slider stops just below the stability limit.
"""),
    code("""
step_plot = plotting.time_step_pair(reference_dt=1e-4, columns=columns, window=plotting.passage_window)
panel = widgets.Panel(
    "paper",
    [
        widgets.slider("dt", sc.dt, 1e-4, 9e-4, 5e-5, description="dt (s)", fmt=".2e"),
        widgets.slider("speed", sc.speed, 5.0, 150.0, 1.0, description="speed (m/s)"),
    ],
    plot=step_plot,
    peaks=columns,
)
panel
"""),
    md("""
The same plot, without a kernel, at `dt = 9e-4 s`, just below the limit, at 300 km/h:
"""),
    code("""
near = {"dt": 9e-4, "speed": sc.speed}
fig = step_plot(widgets.cached_simulate(tt.load_case("paper", near)), near)
figures.save_figure(fig, "fig09c_rk4_near_limit");
"""),
    md("""
## Paper vs ours

The paper's only number for this study is its time step, and the time the car needs to get
all its wheelsets onto the bridge at 300 km/h.
"""),
    checked("""
car = sc.vehicle.car
d = 2 * (car.bogie_semi_spacing + car.axle_semi_spacing)
table = report.compare([
    ("sufficient time step, TTBIS (ours: RK4 limit)", 1e-2, limits.loc["TTBIS (reference case)", "RK4 limit (s)"], "s", "RK4 unstable above it: stiff pads and track"),
    ("sufficient time step, TBI (ours: RK4 limit)", 1e-2, limits.loc["TBI (no track)", "RK4 limit (s)"], "s", "RK4 unstable above it: Hertz contact"),
    ("all wheelsets on the bridge, d / v at 300 km/h", 0.24, d / sc.speed, "s", ""),
])
table["difference_%"] = table["difference_%"].round(6) + 0.0  # no rounding noise in the printout
report.show(table)
"""),
    md("""
## What we learned

- With this track and contact, classical RK4 is stable only up to about `1e-3 s` (with
  track) and `2.5e-3 s` (without); the paper's `1e-2 s` is beyond both, so the paper must
  have used a softer contact and track or a different scheme than the one it names. We say
  so rather than soften the model to make `1e-2 s` work.
- Below the limit the results do not depend on `dt` for practical purposes: the curves of
  Fig. 8 and 9 coincide, and even at the limit the car-body acceleration is within a few
  tenths of a per cent. The error falls with the fourth power of `dt`, as RK4 should.
- The reference case's time step, `2.5e-4 s` (in the parameter table), is about a quarter of
  the limit: not for the car body and the bridge, which are converged at twice that step, but
  for the stiff channels (contact forces, wheelset and rail accelerations), which ring after
  each bridge end and need it to be within 0.5 % of their peaks (at `5e-4 s` they were off by
  3-7 %). The run estimates the step its least resolved mode needs and warns when `dt` is
  coarser (`tt.AccuracyWarning`, `result.info["converged"]`).
- An unconditionally stable scheme (Newmark) at the paper's `1e-2 s` gets the car-body and
  bridge histories within about 1 % (displacements) and a few per cent (car-body
  acceleration): for these outputs `1e-2 s` is indeed sufficient, with such a scheme.
- The results depend on the seeded irregularity only through the excitation; the
  conclusions about `dt` do not.
"""),
]


# --------------------------------------------------------------------------- 03 TBI vs TTBIS
TRACK = [
    md("""
# 03 With and without track at 300 km/h (paper Fig. 10-13 and Table 5)

**Question.** How much does modelling the ballasted track (TTBIS: rails on pads, sleepers,
ballast and subgrade) change the car body's and the bridge's responses, compared with rails
fixed to the bridge (TBI), when one car crosses the 50 m bridge at 300 km/h? And what are the
bridge's natural frequencies and the critical speeds they imply (Table 5)?

**Model variant.** The paper's reference case, `with_track` true (TTBIS) and false (TBI);
10 s of analysis (the car has left the bridge after 0.84 s), RK4 at the reference case's
time step (see notebook 02), the seeded random irregularity (results that depend on it
depend on the seed).
"""),
    code(setup(COMMON | {"modes", "paper", "studies", "widgets"}, numpy=False, warn=True)),
    md("""
## Parameters

Bridge, track, contact and irregularity, then the car (from `data/train.toml`). The bridge beams' `EI` are reconstructed from Table 5's
frequencies with an assumed mass of 1e4 kg/m per beam; most track values are published, not
the paper's (its Table 3 is missing from our copy).
"""),
    code("""
sc = tt.load_case("paper")
plotting.parameter_table(sc, ["speed", "duration", "dt", "bridge.", "track.", "contact.", "irregularity."])
"""),
    code("""
plotting.parameter_table(sc, ["vehicle."])
"""),
    md("""
## The two passages
"""),
    code("""
runs = plotting.track_pair(widgets.cached_simulate(sc), {})
crossing = plotting.crossing_time(sc)
peaks = plotting.peak_table(runs, ["car0.bounce", "car0.bounce.acc", "car0.sway", "car0.sway.acc", "car0.pitch", "car0.roll", "bridge.right.mid", "bridge.left.mid"])
peaks.T
"""),
    md(CONTACT_LOSS),
    code("""
warnings.filterwarnings("ignore", category=tt.ContactLossWarning)
"""),
    md("""
## Try it: speed and rail pad stiffness

The panel runs the TTBIS passage for the sliders' setting and the TBI passage for the same
setting (without track the pads do not exist, so only the speed matters there). Speed in
m/s; pad stiffness as a factor of the reference `k_p = 1.2e8 N/m`. The time axis ends 1 s
after the last axle has left the bridge.
"""),
    code("""
kp = sc.track.kp
panel = widgets.Panel(
    "paper",
    [
        widgets.slider("speed", sc.speed, 2.0, 150.0, 1.0, description="speed (m/s)"),
        widgets.slider("track.kp", 1.0, 0.1, 10.0, 0.1, description="pad stiffness / 1.2e8 N/m"),
    ],
    plot=plotting.with_and_without_track(["car0.bounce", "car0.bounce.acc", "bridge.right.mid"], window=plotting.passage_window),
    peaks=["car0.bounce", "car0.bounce.acc", "car0.sway", "bridge.right.mid"],
    transforms={"track.kp": lambda factor: {"track.kp": factor * kp}},
)
panel
"""),
    md("""
## Car body: vertical and lateral (paper's Fig. 10)

Made with the same plotting function as the panel, at the reference setting. Downward and
rightward positive.
"""),
    code("""
window = {"tmax": 3.0, "marks": {"last axle leaves": crossing}}
fig = plotting.histories(runs, ["car0.bounce", "car0.sway", "car0.bounce.acc", "car0.sway.acc"], ncols=2, **window)
figures.save_figure(fig, "fig10_car_body");
"""),
    md("""
## Car body: pitch and roll (paper's Fig. 11)

Pitch positive nose up, roll positive right side down.
"""),
    code("""
fig = plotting.histories(runs, ["car0.pitch", "car0.roll", "car0.pitch.acc", "car0.roll.acc"], ncols=2, **window)
figures.save_figure(fig, "fig11_car_body_rotation");
"""),
    md("""
## Bridge midpoints (paper's Fig. 12)

The two beams differ slightly in stiffness (Table 5), and the two rails have independent
irregularities. After the car has left, the bridge vibrates freely in its first mode; with
track it does so more slowly, because the track's mass (about 12 % of the beam's) moves with
it.
"""),
    code("""
fig = plotting.histories(runs, ["bridge.right.mid", "bridge.left.mid"], ncols=2, width=10.5, **window)
figures.save_figure(fig, "fig12_bridge_midpoint");
"""),
    md("""
## After the car has left the bridge (paper's Fig. 13)

The whole 10 s: the car needs `(L + d) / v` = (50 + 20) m / 83.3 m/s = 0.84 s to cross, and
then runs on the rigid approach with the irregularity continuing, so its car body settles in
its own (suspension) frequencies while the bridge rings down (1 % damping in its first mode,
mass-proportional as in the paper's Eq. 5, so 0.25 % in its second).

*The paper and our model differ here.* The paper's text describes the train still
oscillating on a flexible track after the bridge ("minimal oscillations continue in the
simulation analysis with the track"); its equations, and ours, carry the track in the span's
sine modes only, so after the bridge our car runs on rigid ground. The late oscillations of
our TTBIS car come from the bridge and the irregularity, not from a track beyond the bridge.
"""),
    code("""
fig = plotting.histories(runs, ["car0.bounce", "car0.bounce.acc"], marks={"last axle leaves": crossing})
figures.save_figure(fig, "fig13_after_bridge");
"""),
    code("""
fig = plotting.histories(runs, ["bridge.right.mid"], marks={"last axle leaves": crossing}, panel_letters=False)
"""),
    md("""
## Bridge frequencies and critical speeds (paper's Table 5)

Eq. 19, `f_j = j^2 pi / (2 L^2) sqrt(EI / mu)`, for each bare beam, and Eq. 20,
`v_cr = d f_j / i` with `d` = 20 m (first to last axle) and `i` = 1. Our beams are
reconstructed from this very table, so agreement is by construction; the last column is what
the same formula gives if the track's mass (rail, sleepers and ballast, about 12 % of the
beam's) moved with the beam, which lowers the frequencies of the TTBIS structure by about
5 %.
"""),
    code("""
table5 = modes.bridge_modes(sc)
track_mass = sc.track.rail.mu + (sc.track.ms + sc.track.mba) / sc.track.spacing
beams = {"right": sc.bridge.right, "left": sc.bridge.left}
table5["frequency with track mass (Hz)"] = [
    modes.beam_frequency(beams[b].EI, beams[b].mu + track_mass, sc.bridge.length, j) for b, j in zip(table5["beam"], table5["mode"], strict=True)
]
table5.set_index(["beam", "mode"])
"""),
    md("""
## Paper vs ours

The peaks are the largest absolute values over the 10 s, at every time step. The
differences are discussed below the table.
"""),
    checked("""
tbi, ttbis = peaks.loc[plotting.TBI], peaks.loc[plotting.TTBIS]
q = paper.quoted
rows = [
    ("TBI: car-body bounce", q("ref.tbi.car0.bounce"), tbi["car0.bounce"], "m", "reconstructed bridge mass and car"),
    ("TTBIS: car-body bounce", q("ref.ttbis.car0.bounce"), ttbis["car0.bounce"], "m", "reconstructed bridge mass and car"),
    ("TBI: car-body bounce acc.", q("ref.tbi.car0.bounce.acc"), tbi["car0.bounce.acc"], "m/s^2", "seeded irregularity, suspension damping"),
    ("TTBIS: car-body bounce acc.", q("ref.ttbis.car0.bounce.acc"), ttbis["car0.bounce.acc"], "m/s^2", "seeded irregularity, suspension damping"),
    ("TBI: car-body sway", q("ref.tbi.car0.sway"), tbi["car0.sway"], "m", "ours couples roll and sway at CG height"),
    ("TTBIS: car-body sway", q("ref.ttbis.car0.sway"), ttbis["car0.sway"], "m", "ours couples roll and sway at CG height"),
    ("sway TTBIS / TBI", q("ref.ttbis.car0.sway") / q("ref.tbi.car0.sway"), ttbis["car0.sway"] / tbi["car0.sway"], "-", "roll-driven sway barely feels the track"),
    ("crossing time (L + d) / v", 0.84, crossing, "s", ""),
]
for side in ("right", "left"):
    beam = table5[table5["beam"] == side]
    rows += [(f"Table 5 {side}: f{j}", f, ours, "Hz", "EI reconstructed from Table 5")
             for j, f, ours in zip(beam["mode"], q(f"table5.{side}.f"), beam["frequency_hz"], strict=True)]
    rows += [(f"Table 5 {side}: v_cr{j}", v, ours, "m/s", "v = 20 m * f")
             for j, v, ours in zip(beam["mode"], q(f"table5.{side}.v"), beam["critical_speed_m_s"], strict=True)]
table = report.compare(rows)
table["difference_%"] = table["difference_%"].round(6) + 0.0  # no rounding noise in the printout
report.show(table)
"""),
    md("""
### Where our sway comes from

The same TTBIS passage with smooth rails, with two equal beams (both with the right beam's
`EI`), and with both.
"""),
    code("""
sources = {
    "reference case": {},
    "smooth rails": {"irregularity": False},
    "equal beams": {"bridge.EI": sc.bridge.right.EI},
    "smooth rails, equal beams": {"irregularity": False, "bridge.EI": sc.bridge.right.EI},
}
sway = pd.DataFrame({name: widgets.cached_simulate(tt.load_case("paper", ov)).peaks()[["car0.sway", "car0.roll", "car0.sway.acc", "car0.roll.acc"]] for name, ov in sources.items()}).T
sway
"""),
    md("""
### The geometric stiffness of the preloads

Our model includes the linearised moment of the static preloads (the car body's weight acts
0.8 m above the air springs that carry it, which takes `m g h` = 3.3e5 N m/rad from its roll
stiffness of about 1.6e6 N m/rad); the paper's printed equations leave it out. Its effect on
the lateral peaks, with (`on`) and without (`off`) it:
"""),
    code("""
studies.geometric_stiffness_effect()
"""),
    md("""
**Why they differ.**

- *Car-body bounce* is about 7 % above the paper's for both models, and, as in the paper,
  slightly smaller with track. It is dominated by the quasi-static sag of the car body into
  the deflecting bridge, so it mostly reflects the bridge's stiffness and the car's weight;
  both are reconstructed (the beams' `EI` from Table 5 with an assumed mass of 1e4 kg/m, the
  car from a published Shinkansen-type car), not the paper's missing Table 1.
- *Car-body acceleration* is 6-12 % below the paper's. It depends on the irregularity
  (ours: a seeded profile with a standard deviation of 1 mm; the paper's amplitude is not
  stated) and on the suspension damping (published, not the paper's). In our model the track
  changes it by less than 1 %; in the paper it drops by 6 %.
- *Lateral outputs and the geometric stiffness.* The paper's printed equations omit the
  geometric stiffness of the preloads, ours include it: it raises car-body roll by about
  40 % and sway by about 8 % (table above), so part of the difference below is this term.
- *Sway* is 25 (TBI) to 45 (TTBIS) times the paper's, and the track does not halve it. The
  table above shows where ours comes from: mostly from **roll**, because the right beam is
  7 % softer than the left (Table 5) and sags more, tilting the track; the two rails'
  independent irregularities add the rest and most of the lateral acceleration. With equal
  beams and smooth rails there is no lateral motion at all. Roll moves the car body sideways
  because its lateral springs and the wheel-rail restraints act below its centre of gravity;
  the paper's equations, whose lateral response is much smaller, appear to decouple sway
  from roll. Our lateral, roll and yaw parameters are also the weakest-sourced (a published
  ICE car), so compare the lateral trends, not their size.
- *Table 5* agrees by construction (to the rounding of the printed values): our beams'
  `EI` were derived from it.
"""),
    md("""
## What we learned

- Modelling the ballasted track changes the car body's vertical response at 300 km/h on a
  50 m span by a few per cent only: the track's layers are stiff compared with the
  suspensions and the bridge, and the car body feels mostly the bridge's slow deflection.
  The paper reaches the same conclusion for the displacement.
- The bridge midpoint deflects slightly less with track, whose layers spread the wheel
  loads and whose mass lowers the bridge's frequencies (by about 5 % if it moved with the
  beam).
- After the car has left (0.84 s), the car body settles within a few seconds while the
  lightly damped bridge keeps ringing (Fig. 13's window).
- Our lateral response is one to two orders of magnitude larger than the paper's: it is
  roll-driven (the two beams differ, the rails' irregularities differ) and our equations keep
  the roll-sway coupling below the centre of gravity; compare trends, not absolute lateral
  values, with the paper.
- The critical speeds of Table 5 (18, 72, 163 and 289 m/s for the right beam) come from the
  bare beams; with the track's mass they would be about 5 % lower.
"""),
]


NOTEBOOKS = {
    "00_index.ipynb": INDEX,
    "01_validation.ipynb": VALIDATION,
    "02_time_step.ipynb": TIME_STEP,
    "03_tbi_vs_ttbis.ipynb": TRACK,
}


if __name__ == "__main__":
    main(NOTEBOOKS, __doc__.splitlines()[0])
