"""Write notebooks 04-07 (the parametric studies) from the cell lists below.

Usage (from the repository root)::

    python notebooks/build_notebooks_b.py              # write the notebooks, no outputs
    python notebooks/build_notebooks_b.py --execute    # also run them (regenerates figures)
    python notebooks/build_notebooks_b.py --execute 04_speed_sweep.ipynb

The notebooks are stored without outputs and without widget state; their paper-vs-ours
numbers are guarded by the regression tests (tests/test_regression_studies.py).
Running them writes ``figures/fig14_*.png`` ... ``figures/fig26_*.png``.
"""

from __future__ import annotations

from nbbuild import checked, code, main, md

SETUP = """\
%matplotlib inline
import ttbis_core as tt
from ttbis_core import figures, modes, notebook, paper, plotting, report, studies, widgets

session = notebook.setup()"""

CONTACT = """\
**About the `warnings` column.** In most passages a wheel-rail force goes briefly tensile,
mostly when a wheel leaves the bridge: the rails end at the bridge ends (the approaches are
rigid: the paper's equations carry the track in the span's sine modes, although its text
describes a track that continues), where the slope of the deflected rail jumps, and the
linear contact spring is pulled for an instant. A real wheel would lift off; the linear
contact model does not represent that (see the README). It shows in the contact forces,
which these studies do not use. The sweep keeps each run's messages in its `warnings`
column; we count them here rather than print them."""

CONTACT_CHECK = """\
Are the car-body and bridge outputs affected? A contact spring four times softer than the
linearised Hertz spring makes the wheel's impact at the bridge end much softer; the peaks of
the reference passage hardly change:"""

MODEL_NAMES = """\
**Model variants.** TBI (*train-bridge interaction*, `with_track = False`): the rail is
fixed to the bridge beam. TTBIS (*train-track-bridge interaction system*,
`with_track = True`): each rail lies on pads, sleepers and ballast on its own bridge beam.
The car is the 31-DOF car of `data/train.toml`; the bridge is two simply supported beams,
one under each rail (`data/bridge.toml`); a random vertical irregularity (seed 1) excites
both rails."""

CONTACT_RUNS = """\
Where the wheel-rail force went most tensile in these runs (negative: tension), at which
time and where: `x` just beyond `L` is a wheel leaving the bridge, where the rail's slope
jumps (see the README on this limitation). The car-body and bridge outputs hardly depend on it
(notebook 04 checks this with a softer contact spring); the contact forces themselves are
not to be trusted there."""

PANEL_NOTE = """\
The panel needs a running kernel: a passage is computed when you release the slider (and
cached). The text under the slider prints the case, the overrides and the peaks of the run,
so any setting can be re-run with `tt.simulate(tt.load_case(case, overrides))`. The static
figure below the panel is the same plotting function at the panel's starting setting."""


def setup_cells(parameters_call):
    """The set-up cell and the parameter table of a study."""
    return [
        code(SETUP),
        md("The parameters that matter here, read from `data/` by `studies.parameters`:"),
        code(parameters_call),
    ]


def paper_vs_ours(call, text):
    """The closing comparison: a checked table and the reasons for the differences."""
    return [
        md("""
## Paper vs ours

Every number the paper's text quotes for this study (`ttbis_core.paper.QUOTED`), ours next to
it and the difference in percent. Our bridge and vehicle parameters are partly published and
partly reconstructed (the paper's Tables 1, 3 and 4 are missing; see `data/*.toml`), and no
constant was tuned to meet the paper's numbers.
"""),
        checked(f"report.show({call}, digits=3)"),
        md(text),
    ]


# --------------------------------------------------------------------------- 04 speed
SPEED = [
    md("""
# 04 Speed sweep: peak responses from 2 to 150 m/s (paper Fig. 14-16)

**Question.** How do the largest responses of the car body and of the bridge beams change
with the speed of the car, with and without the track, and do they peak at the critical
speeds of the paper's Table 5?

**Resolution, as in the paper.** Speeds from 2 to 150 m/s in steps of 1 m/s (149 speeds),
both models: 298 passages of 10 s (the paper's analysis time) of the reference case
(`data/paper.toml`: one car, 50 m bridge). A point of a curve is the largest absolute value
of that output over every time step of its passage. Below about 7 m/s the car does not get
across the bridge within the 10 s (at 2 m/s it covers 20 m), as in the paper's setting.
"""),
    md(MODEL_NAMES),
    *setup_cells('studies.parameters({"speed": 300 / 3.6})'),
    md("""
The speed in the table is the reference speed (300 km/h); here it is swept.

## Critical speeds (Table 5)

Eq. 20: $v_{cr,j} = d\\, f_j / i$ with $d$ = 20 m from the first to the last axle and one
half cycle ($i = 1$); $f_j$ from Eq. 19 for the bare girders. The girders are reconstructed
from Table 5's frequencies, so this reproduces Table 5 by construction. The speeds below
150 m/s are marked in the figures.
"""),
    code("""
sc = tt.load_case("paper")
marks = studies.critical_speeds(sc, vmax=150)
modes.bridge_modes(sc)
"""),
    md("## The sweep: 298 passages"),
    code("""
table = studies.speed_sweep(studies.SPEEDS, progress=session.progress)
table.groupby("with_track")[["speed", "dt"]].agg(["count", "min", "max"])
"""),
    md(CONTACT),
    code("studies.warning_counts(table)"),
    md(CONTACT_CHECK),
    code("""
contact = studies.runs({"Hertz, about 1.2e9 N/m": {}, "3e8 N/m": {"contact.stiffness": 3e8}})
plotting.peak_table(contact, studies.PANEL + ["car0.sway.acc", "car0.pitch.acc"])
"""),
    md(f"""
## Interactive: one speed

Move the `speed` slider (m/s). Left: the histories of both models at that speed (to one
second after the last axle has left the bridge). Right: the swept peak curves, with circles
at the chosen speed; the circles are the peaks of the histories on the left, so they sit on
the curves.

{PANEL_NOTE}
"""),
    code("""
panel = widgets.Panel(
    "paper",
    [widgets.slider("speed", 83, 2, 150, 1, description="speed (m/s)")],
    studies.sweep_panel(table, "speed", studies.PANEL, marks=marks),
    peaks=studies.PANEL,
)
panel
"""),
    code("""
fig = studies.snapshot(panel)
figures.save_figure(fig, "fig14_speed_panel");
"""),
    md("""
## Fig. 14: car-body displacement and acceleration against speed

Vertical (bounce) and lateral (sway) displacement and acceleration of the car body.
"""),
    code("""
fig = studies.plot_sweep(table, "speed", studies.CAR_BODY, marks=marks)
figures.save_figure(fig, "fig14_speed_car_body");
"""),
    md("""
The bounce grows with speed up to a maximum in the mid-forties and falls beyond; near the
first critical speed (18-19 m/s) bounce and acceleration have a local maximum. The two
models differ little: the track changes the car-body response by a few percent. Sway is
largest at low speeds (7-8 m/s).

## Fig. 15: car-body rotations against speed
"""),
    code("""
fig = studies.plot_sweep(table, "speed", studies.ROTATION, marks=marks)
figures.save_figure(fig, "fig15_speed_rotation");
"""),
    md("""
Roll follows sway (Fig. 14b), as in the paper. Pitch is largest around 58-61 m/s.

## Fig. 16: bridge midpoints against speed
"""),
    code("""
fig = studies.plot_sweep(table, "speed", studies.BRIDGE, marks=marks)
figures.save_figure(fig, "fig16_speed_bridge");
"""),
    md("""
The midpoints have a local maximum near the first critical speed and a broad maximum in
the sixties. At low speed the response is quasi-static; at 5 m/s, where the car crosses the
midspan slowly, both models give the same deflection, because the track passes the whole
weight of the car down to the girder:
"""),
    code("""
table[table["speed"] == 5][["with_track", "peak.bridge.right.mid", "peak.bridge.left.mid"]]
"""),
    md("""
## Where the peaks are

The paper names two acceleration maxima and two bridge maxima, close to the first two
critical speeds. We split the speed range halfway between the right beam's $v_{cr,1}$ and
$v_{cr,2}$ and take, in each part, the most prominent local maximum of the curve (its height
above the surrounding curve), so that a curve still rising at the split does not count.
"""),
    code("""
edges = studies.speed_bands(sc)
print("bands (m/s):", [round(e, 1) for e in edges])
studies.band_peaks(table, "speed", "car0.bounce.acc", edges)
"""),
    code("""studies.band_peaks(table, "speed", "bridge.right.mid", edges)"""),
    *paper_vs_ours(
        "studies.speed_versus_paper(table, sc)",
        """
**Why they differ.**

- *Car-body bounce, magnitude.* Our maximum is about 0.04 m; the paper's Fig. 14a gives
  6.3e-3 m (TBI) and 5.12e-3 m (TTBIS). Our curve passes about 0.026 m at 83 m/s, in line with
  the paper's own Fig. 10 (0.025 and 0.024 m at 300 km/h). A curve that peaks at 6.3e-3 m
  cannot pass through 0.024 m at 83 m/s, so Fig. 14a must show another measure of the
  car-body displacement (for instance the motion about the quasi-static sag); the text does
  not say which. We report the displacement from static equilibrium, as in every other
  notebook. The *speed* of the maximum (44-46 m/s) agrees with the paper's 45 m/s.
- *Acceleration peaks.* The first (19-20 m/s) agrees with the paper's 18-20 m/s and with
  $v_{cr,1}$ = 18.1-18.7 m/s. Above 45 m/s our acceleration forms a broad plateau up to about
  100 m/s, with only small local maxima; the most prominent one is at 51 m/s (TBI) and
  91 m/s (TTBIS), while the paper reports 69 and 66 m/s. Which local maximum of a plateau is
  the highest depends on details (the irregularity, the reconstructed suspension damping).
- *Bridge midpoint.* The first peak (18-19 m/s) agrees with the paper's 20 m/s. The second
  (64-67 m/s) is below the paper's 75 m/s. The paper relates it to $v_{cr,2}$ = 72-75 m/s;
  but mode 2 has a node at midspan, so a midspan maximum there is mode 1 amplified by the
  passage, whose speed depends on the girder's mass and stiffness, which we reconstructed.
  The TBI maximum (0.046 m) is 14 % below the paper's 0.053 m. The TTBIS maximum is about
  the same as the TBI one in our model but half of it in the paper's: the track cannot change
  the quasi-static part of the deflection (the whole weight still reaches the girder, see
  the 5 m/s values above), and our girders (1e4 kg/m each, reconstructed) are almost nine
  times heavier than the track on them (about 1.2e3 kg/m per rail: rail, sleepers, ballast),
  so it changes the dynamic part little. A halving, as in the
  paper, would need a different bridge or a different load path in the paper's TTBIS model,
  which its text does not describe.

## What we learned

- The car-body bounce peaks near 45 m/s and the accelerations and bridge midpoints have a
  local maximum at the first critical speed (about 18-19 m/s), as the paper finds; the
  speeds of these maxima agree with the paper's within a few m/s.
- Modelling the track changes the peak responses of the car body and of the bridge by a
  few percent across the whole speed range with our parameters; it shifts the bridge
  maxima to slightly lower speeds (the track's mass lowers the frequencies).
- Two of the paper's numbers cannot be reproduced and look inconsistent with its own
  figures: the car-body bounce of Fig. 14a (4 times below Fig. 10's at 83 m/s) and a TTBIS
  bridge deflection of half the TBI one (the quasi-static part cannot change).
- Above 45 m/s the car-body acceleration has no single peak in our model but a plateau.
""",
    ),
]

# --------------------------------------------------------------------------- 05 span
SPAN = [
    md("""
# 05 Bridge length: spans from 5 to 150 m at 300 km/h (paper Fig. 17-21)

**Question.** How does the span of the bridge change the responses of the car body and of
the bridge, with and without track, at 300 km/h?

**How the bridge changes with its span.** The paper does not say. We take the
straightforward reading: the beams keep the reference beams' flexural rigidity $EI$ and
mass $\\mu$ (`data/bridge.toml`), so their frequencies fall as $1/L^2$ ($f_1$ = 0.90 Hz at
50 m, 5.65 Hz at 20 m, 0.10 Hz at 150 m) and their static sag grows as $L^3$. A real long
span would be much stiffer; the long-span end of our sweep follows from this reading, not
from a design.

**Resolution, as in the paper.** Histories for $L$ = 20, 40, 60 and 80 m, both models
(Fig. 17-19); peaks for $L$ = 5 to 150 m in 1 m steps, both models: 292 passages of 10 s
(Fig. 20-21). Short spans are stiff: where the case's time step is beyond the RK4
stability limit ($L \\le$ 7 m), the run uses 0.8 times the limit (`studies.stable_dt`).
"""),
    md(MODEL_NAMES),
    *setup_cells('studies.parameters({"speed": 300 / 3.6})'),
    md("""
The span in the table is the reference; here it varies.

## Resonant spans

At a fixed speed $v$, Eq. 20 with $f_j(L) = f_j(1\\,\\mathrm{m}) / L^2$ gives the spans at
which $d f_j = v$: $L = \\sqrt{d\\, f_j(1\\,\\mathrm{m}) / v}$ (right and left beam, modes 1
and 2). They are marked in the sweep figures.
"""),
    code("""
sc = tt.load_case("paper")
marks = studies.resonant_lengths(sc, speed=sc.speed, lmax=150)
marks
"""),
    md("## Fig. 17-19: four spans, histories"),
    code("""
spans = studies.span_runs((20.0, 40.0, 60.0, 80.0), speed=sc.speed)
fig = plotting.side_by_side(spans, studies.CAR_BODY, tmax=3.0)
figures.save_figure(fig, "fig17_span_car_body");
"""),
    md("""
The longer the span, the deeper and later the car body's largest excursion: the car rides
the sagging bridge down and up again. Short spans hardly move the car body (at 20 m the
bridge sags by under a millimetre).
"""),
    code("""
fig = plotting.side_by_side(spans, studies.ROTATION, tmax=3.0)
figures.save_figure(fig, "fig18_span_rotation");
"""),
    code("""
fig = plotting.side_by_side(spans, studies.BRIDGE, tmax=3.0)
figures.save_figure(fig, "fig19_span_bridge");
"""),
    md(CONTACT_RUNS),
    code("studies.contact_loss({f'{m}, {k}': r for m, g in spans.items() for k, r in g.items()})"),
    md("## The sweep: 292 passages"),
    code("""
table = studies.span_sweep(studies.LENGTHS, speed=sc.speed, progress=session.progress)
table[table["dt"] < sc.dt][["with_track", "bridge.length", "dt"]]
"""),
    md(CONTACT),
    code("studies.warning_counts(table)"),
    md(f"""
## Interactive: one span

Move the `bridge.length` slider (m). Left: the histories of both models for that span.
Right: the swept peak curves with circles at the chosen span. The time step is set for each
span (smaller for short spans, see above) and printed with the overrides.

{PANEL_NOTE}
"""),
    code("""
panel = widgets.Panel(
    "paper",
    [widgets.slider("bridge.length", 50, 5, 150, 1, description="span L (m)")],
    studies.sweep_panel(table, "bridge.length", studies.PANEL, marks=marks),
    peaks=studies.PANEL,
    transforms={"bridge.length": studies.StableDt("bridge.length")},
)
panel
"""),
    code("""
fig = studies.snapshot(panel)
figures.save_figure(fig, "fig20_span_panel");
"""),
    md("## Fig. 20-21: peaks against the span"),
    code("""
fig = studies.plot_sweep(table, "bridge.length", studies.CAR_BODY, marks=marks)
figures.save_figure(fig, "fig20_span_car_body");
"""),
    md("""
The car-body bounce is small (under 1 mm, from the irregularity) on short spans and starts
to rise steeply at about 26-27 m, past the first resonant span (23.3-23.7 m), as the
paper notes ("rises with the bridge length being approximately 26 m"). Because $EI$ is kept,
it then grows with the static sag; the difference between the models grows with the span,
as the paper concludes. The lateral displacement rises to a first maximum at 75-90 m (the
paper: it rises up to 75 m and then stays about the same); ours falls again and then grows
steeply beyond 115 m, where the right and left beams (of slightly different stiffness) sag
by tens of centimetres and so by visibly different amounts. On short spans the lateral
motion comes from the irregularity alone.
"""),
    code("""
fig = studies.plot_sweep(table, "bridge.length", studies.ROTATION, marks=marks)
figures.save_figure(fig, "fig21_span_rotation");
"""),
    md("""
Roll follows sway; the roll acceleration grows only beyond about 110 m in ours (the paper:
from 75 m). The bridge midpoints themselves (not a figure of the paper) show the $L^3$
growth of the sag of a bridge that keeps its cross-section:
"""),
    code("""
fig = studies.plot_sweep(table, "bridge.length", studies.BRIDGE, marks=marks)
figures.save_figure(fig, "fig21_span_bridge");
"""),
    *paper_vs_ours(
        "studies.span_versus_paper(spans)",
        """
**Why they differ.** For 40 m our maxima are within 3 % of the paper's and for 60 m within
14 %; the times of the maxima for 40-80 m agree within 3 %, since they are set by when the
car is over the sagging midspan. For 80 m ours are 22-31 % larger: with $EI$ fixed, the
sag grows as $L^3$, and how much stiffer the paper's longer bridges were (if at all) is not
stated. For 20 m the bridge sags by less than a millimetre, so the car body's largest motion
(under 1 mm, from the irregularity) comes after the car has left the bridge, at 1.3 s,
instead of the paper's 0.5 s, when the car leaves it; the values, 0.9 mm against 1 mm, agree.

## What we learned

- With the bridge's cross-section kept, the span is the strongest parameter of all: the car
  body's and the bridge's displacements grow steeply with it, and the difference between
  TBI and TTBIS grows with the span, as the paper concludes (with our parameters up to
  about 17 % in the car-body bounce at 150 m).
- The car-body bounce starts to grow at about 26 m, past the span at which the first
  critical speed equals 300 km/h (23.3 m).
- For spans up to about 50 m the two models' curves lie almost on top of each other (the
  relative differences are larger only where the responses are tiny): the track can be left
  out there, as the paper says.
- The paper's four quoted maxima are matched within 15 % for 20-60 m and their times for
  40-80 m within 3 %; beyond that the missing bridge data decide.
""",
    ),
]

# --------------------------------------------------------------------------- 06 track
TRACK = [
    md("""
# 06 Track stiffness: rail pads and ballast (paper Fig. 22-23)

**Question.** How do the stiffness of the rail pads $k_p$ and of the ballast $k_b$ change the
car body's response?

**Model variant.** TTBIS (with track), one car at 300 km/h on the 50 m bridge
(`data/paper.toml`). $k_p$ and $k_b$ at 0.1, 0.5, 1, 2 and 10 times the paper's values
($k_p$ = 1.2e8 N/m, $k_b$ = 2.4e8 N/m per rail seat, `data/track.toml`), one at a time; ten
passages of 10 s (the reference passage is in both sets).

**Time step.** Stiffer pads raise the track's highest frequencies: at 10 $k_p$ the RK4
stability limit falls below the case's time step, and the step the rail and contact channels
need to converge falls further. Each run uses
$\\min(\\Delta t_{case},\\ 0.8\\,\\Delta t_{RK4\\,limit},\\ \\Delta t_{accuracy})$
(`studies.stable_dt`).
"""),
    *setup_cells("""
studies.parameters({"speed": 300 / 3.6}, names=["speed", "duration", "dt", "with_track", "track."])
"""),
    md("## Fig. 22: rail-pad stiffness"),
    code("""
kp = studies.stiffness_runs("track.kp", studies.FACTORS)
studies.time_steps(kp)
"""),
    code("""
fig = plotting.histories(kp, studies.CAR_BODY + ["car0.pitch", "car0.roll"], ncols=2, tmax=10.0)
figures.save_figure(fig, "fig22_pad_stiffness");
"""),
    code("""plotting.peak_table(kp, studies.CAR_BODY + ["car0.pitch", "car0.roll"])"""),
    md("""
The curves lie almost on top of each other: in our model the pad stiffness hardly changes
the car body's response, even at 0.1 $k_p$ (the paper: 0.035 against 0.024 m, and a roll
5-6 times larger with the soft pads; ours rolls the same). Two reasons:

1. The rails, like every layer, are represented by the span's sine modes (the paper's four
   modes, half-wavelengths of 12.5 m and more). A rail cannot bend locally under a wheel in
   these modes, so the pads act only through the span-wide deformation of the pad layer,
   which is small next to the girder's.
2. Even locally the effect is small: an infinite rail on pads, ballast and subgrade in
   series sags under one static wheel load by
"""),
    code("studies.local_track_deflection(studies.FACTORS)"),
    md("""
so softening the pads ten times adds about a millimetre under each wheel. The check below
lets the rails bend locally, with 60 sine modes instead of 4 (half-wavelength 0.83 m, of
the order of the rail's characteristic length; it needs a smaller time step):
"""),
    code("""
fine = studies.stiffness_runs("track.kp", (0.1, 1.0), base={"modes": 60})
columns = ["car0.bounce", "car0.bounce.acc", "rail.right.mid"]
plotting.peak_table(fine, columns).join(studies.time_steps(fine))
"""),
    md("""
With local bending the soft pads add about 1.5 mm to the car-body bounce (5 %), as the
estimate above suggests, far from the paper's 11 mm (0.035 against 0.024 m).

## Fig. 23: ballast stiffness
"""),
    code("""
kb = studies.stiffness_runs("track.kb", studies.FACTORS)
studies.time_steps(kb)
"""),
    code("""
fig = plotting.histories(kb, studies.CAR_BODY + ["car0.pitch", "car0.roll"], ncols=2, tmax=10.0)
figures.save_figure(fig, "fig23_ballast_stiffness");
"""),
    code("""plotting.peak_table(kb, studies.CAR_BODY + ["car0.pitch", "car0.roll"])"""),
    md("""
As in the paper, the ballast stiffness leaves the car body's displacement and acceleration
almost unchanged. The paper also sees less roll with soft ballast; ours does not change.

*The paper and our model differ after the bridge.* The paper describes the soft-pad car
still oscillating after it has left the bridge, "as the train only runs on the track after
2 s". Its equations, and ours, carry the track in the span's sine modes: the track ends at
the abutments, and after the bridge our car runs on rigid ground, where the pads no longer
act (README, "What the paper says").
"""),
    md(CONTACT_RUNS),
    code("studies.contact_loss({**kp, **kb})"),
    md(f"""
## Interactive: pad and ballast stiffness

The two sliders are factors of the reference stiffnesses ($k_p$ = 1.2e8 N/m,
$k_b$ = 2.4e8 N/m). Each setting is drawn against the reference at the same time step; the
time step is the one stable for the stiffest setting (10 and 10), used for every setting of
the panel.

{PANEL_NOTE}
"""),
    code("""
factors = studies.factor_transforms(["track.kp", "track.kb"])
reference = {**factors["track.kp"](1.0), **factors["track.kb"](1.0)}
panel = widgets.Panel(
    "paper",
    [
        widgets.slider("track.kp", 1.0, 0.1, 10.0, 0.1, description="k_p / 1.2e8 N/m"),
        widgets.slider("track.kb", 1.0, 0.1, 10.0, 0.1, description="k_b / 2.4e8 N/m"),
    ],
    studies.versus_reference(studies.CAR_BODY, reference, label="reference k_p, k_b"),
    peaks=["car0.bounce", "car0.bounce.acc", "car0.sway"],
    base={"dt": studies.panel_dt([{**factors["track.kp"](10.0), **factors["track.kb"](10.0)}])},
    transforms=factors,
)
panel
"""),
    code("""
fig = studies.snapshot(panel)
figures.save_figure(fig, "fig22_track_panel");
"""),
    *paper_vs_ours(
        "studies.stiffness_versus_paper(kp, studies.FACTORS)",
        """
**Why they differ.** For the stiffer pads (0.5 to 10 $k_p$) our car-body bounce is 7 % above
the paper's "almost 0.024 m" and the acceleration 7-8 % below its "about 0.8 m/s²"; these
are the reference passage's differences (notebook 03), from the partly published, partly
reconstructed vehicle and bridge data. For 0.1 $k_p$ the paper's response grows by half (0.035 m,
1.1 m/s²); ours grows by 2 % (5 % with locally bending rails). A pad ten times softer adds
about a millimetre of track deflection under a wheel (estimate above), so the paper's
11 mm more car-body sag needs a softer track than the pad alone gives in our model, or a
different track model; the paper's Table 3 with the other track parameters is missing, and we
used published values (Zhai et al.) for them.

## What we learned

- With the paper's stiffnesses and published track masses, the rail pads and the ballast
  barely change the car body's response: the car rides the bridge's sag (tens of
  millimetres), next to which the track's own deflection (about a millimetre) is small.
- With the paper's four sine modes the rail cannot bend locally; with 60 modes the soft
  pads add about 5 % to the car-body bounce, consistent with a simple beam-on-foundation
  estimate.
- Stiff pads raise the track's frequencies: at 10 $k_p$ RK4 is stable below about 4.3e-4 s
  but needs about 1e-4 s for converged rail and contact channels, and the study uses that
  step (`studies.stable_dt`), smaller than the case's 2.5e-4 s.
- The paper's large effect of soft pads (+46 % displacement, +38 % acceleration) is not
  reproduced.
""",
    ),
]

# --------------------------------------------------------------------------- 07 wagons
WAGONS = [
    md("""
# 07 Multiple wagons (paper Fig. 24-26)

**Question.** How do a motor car and the wagons behind it interact with the bridge, and why
does the bridge vibrate least for some numbers of wagons?

**Model variant.** TTBIS (with track) at 300 km/h on the 50 m bridge (`data/paper.toml`),
a train of identical 31-DOF cars (`cars` override; `data/train.toml`: 5.16 m between the
last wheel of a car and the first of the next, so the car centres are 25.16 m apart).
Each car adds 31 DOFs. Fig. 24-25: the motor car and four wagons (`cars = 5`); Fig. 26:
0 to 7 wagons (`cars` = 1 to 8). Eight passages of 10 s.
"""),
    *setup_cells("""
names = ["speed", "duration", "dt", "with_track", "bridge.length", "vehicle.cars", "vehicle.gap",
         "vehicle.car.bogie_semi_spacing", "vehicle.car.axle_semi_spacing"]
studies.parameters({"cars": 5}, names=names)
"""),
    code("""
trains = studies.wagon_runs(range(1, 9))
train = trains[5]
"""),
    md(CONTACT_RUNS),
    code("studies.contact_loss(trains)"),
    md("## Fig. 24-25: motor car and four wagons"),
    code("""
fig = plotting.histories(studies.per_car(train), studies.CAR_BODY, ncols=2, tmax=4.0)
figures.save_figure(fig, "fig24_wagons_car_body");
"""),
    code('studies.car_peaks(train, "bounce")'),
    md("""
The cars reach their largest bounce one after another, about $s/v$ = 25.16 / 83.3 = 0.30 s
apart, as they cross the midspan. Wagons 1 and 2 sink most: they meet a bridge already
swinging down under the cars ahead. The third wagon's bounce is the smallest of the
wagons, as in the paper: it arrives when the bridge swings back up.
"""),
    code("""
fig = plotting.histories(studies.per_car(train), ["car0.pitch", "car0.roll"], tmax=4.0)
figures.save_figure(fig, "fig25_wagons_rotation");
"""),
    md("## Fig. 26: bridge midpoint for 0 to 7 wagons"),
    code("""
runs = {studies.wagons_label(n): r for n, r in trains.items()}
fig = plotting.histories(runs, studies.BRIDGE, tmax=6.0)
figures.save_figure(fig, "fig26_wagons_bridge");
"""),
    code("""
bridge = studies.wagon_table(trains)
bridge
"""),
    code("""
fig = studies.wagon_bars(bridge)
figures.save_figure(fig, "fig26_wagons_bridge_peaks");
"""),
    md("""
The largest deflection during the passage cannot fall when a wagon is added (it is the same
run up to the moment the extra wagon arrives, and the bridge peaks within the first
three cars). What depends strongly on the number of wagons is the vibration the train leaves
behind: after the last axle has left the bridge, the midpoint swings least with **3 and
7 wagons** (4 and 8 cars), as the paper finds.

## Why 4 and 8 cars: the train as a periodic load

The cars load the bridge one after another, every $T = s / v$ (car-centre spacing $s$ over
speed $v$), a loading frequency $f_v = v / s$. After the train has left, mode 1 rings with
the sum of one contribution per car, each delayed by $T$. $N$ equal contributions of
frequency $f_1$ cancel when the train takes a whole number of bridge periods,
$N f_1 T = k$, i.e. for $N = k\\, f_v / f_1$ cars:
"""),
    code("studies.loading_frequencies(train.scenario).T"),
    md("""
$f_v$ = 3.31 Hz and $f_1$ = 0.90 Hz (right beam), so $N$ = 3.7 and 7.3 cars: the nearest
whole trains are 4 and 7-8 cars, where the residual vibration is smallest (3 and 7
wagons). The same ratio explains the cars' bounce in Fig. 24: the phase of the bridge's
swing when a car arrives advances by $f_1 T$ = 0.27 of a period per car.
"""),
    md(f"""
## Interactive: number of cars

Move the `cars` slider (1 = the motor car alone, 8 = motor car and seven wagons): the
car-body bounce of every car and the right bridge midpoint.

{PANEL_NOTE}
"""),
    code("""
panel = widgets.Panel(
    "paper",
    [widgets.slider("cars", 5, 1, 8, 1, description="cars", integer=True)],
    studies.train_panel(),
    peaks=["car0.bounce", "bridge.right.mid"],
    base={"dt": studies.panel_dt([{"cars": 8}])},
)
panel
"""),
    code("""
fig = studies.snapshot(panel)
figures.save_figure(fig, "fig24_wagons_panel");
"""),
    *paper_vs_ours(
        "studies.wagons_versus_paper(train, bridge)",
        """
**Why they differ.** The motor car's bounce (0.029 m) and the times of the cars' maxima
(within 0.1 s; the car spacing and the speed fix them) agree with the paper's. The wagons'
bounces follow the paper's pattern (wagon 1 largest, wagon 3 smallest) but are larger,
by 16-87 %: how much a wagon sinks depends on the phase and amplitude of the bridge's swing
when it arrives, which the reconstructed girder (its mass and damping are not in the paper)
and the published car data set. The numbers of wagons with the smallest bridge response
(3 and 7) agree; ours is the vibration left after the train, which is what varies with the
number of wagons.

## What we learned

- The cars' responses differ although the cars are identical: each meets the bridge in a
  different phase of its swing; the car-centre spacing and the speed set that phase.
- The train is a periodic load of frequency $v/s$ = 3.31 Hz; when a whole number of bridge
  periods fits in the train's passage (3.7 and 7.3 cars at 300 km/h on this bridge), the
  cars' contributions to the free vibration cancel: hence the minima at 3 and 7 wagons.
- The largest deflection during the passage is set by the first three cars; more wagons do
  not increase it at this speed.
""",
    ),
]

NOTEBOOKS = {
    "04_speed_sweep.ipynb": SPEED,
    "05_bridge_length.ipynb": SPAN,
    "06_track_stiffness.ipynb": TRACK,
    "07_multiple_wagons.ipynb": WAGONS,
}


if __name__ == "__main__":
    main(NOTEBOOKS, __doc__.splitlines()[0])
