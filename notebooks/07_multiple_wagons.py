# %% [markdown]
# # 07 Multiple wagons (paper Fig. 24-26)
#
# **Question.** How do a motor car and the wagons behind it interact with the bridge, and why
# does the bridge vibrate least for some numbers of wagons?
#
# **Model variant.** TTBIS (with track) at 300 km/h on the 50 m bridge (`data/paper.toml`),
# a train of identical 31-DOF cars (`cars` override; `data/train.toml`: 5.16 m between the
# last wheel of a car and the first of the next, so the car centres are 25.16 m apart).
# Each car adds 31 DOFs. Fig. 24-25: the motor car and four wagons (`cars = 5`); Fig. 26:
# 0 to 7 wagons (`cars` = 1 to 8). Eight passages of 10 s.

# %%
# %matplotlib inline
import ttbis_core as tt  # noqa: F401 (for your own runs: tt.simulate(tt.load_case(...)))
from ttbis_core import figures, notebook, plotting, studies, widgets

session = notebook.setup()

# %% [markdown]
# The parameters that matter here, read from `data/` by `studies.parameters`:

# %%
names = [
    "speed",
    "duration",
    "dt",
    "with_track",
    "bridge.length",
    "vehicle.cars",
    "vehicle.gap",
    "vehicle.car.bogie_semi_spacing",
    "vehicle.car.axle_semi_spacing",
]
studies.parameters({"cars": 5}, names=names)

# %%
trains = studies.wagon_runs(range(1, 9))
train = trains[5]

# %% [markdown]
# Where the wheel-rail force went most tensile in these runs (negative: tension), at which
# time and where: `x` just beyond `L` is a wheel leaving the bridge, where the rail's slope
# jumps (see the README on this limitation). The car-body and bridge outputs hardly depend on it
# (notebook 04 checks this with a softer contact spring); the contact forces themselves are
# not to be trusted there.

# %%
studies.contact_loss(trains)

# %% [markdown]
# ## Fig. 24-25: motor car and four wagons at 300 km/h

# %%
speed = train.scenario.speed
title = f"motor car and four wagons at {speed * 3.6:.0f} km/h ({speed:.1f} m/s), with track"
fig = plotting.histories(plotting.per_car(train), studies.CAR_BODY, ncols=2, tmax=4.0, title=title)
figures.save_figure(fig, "fig24_wagons_car_body")

# %%
studies.car_peaks(train, "bounce")

# %% [markdown]
# The cars reach their largest bounce one after another, about $s/v$ = 25.16 / 83.3 = 0.30 s
# apart, as they cross the midspan. Wagons 1 and 2 sink most: they meet a bridge already
# swinging down under the cars ahead. The third wagon's bounce is the smallest of the
# wagons, as in the paper: it arrives when the bridge swings back up.

# %%
fig = plotting.histories(plotting.per_car(train), ["car0.pitch", "car0.roll"], tmax=4.0)
figures.save_figure(fig, "fig25_wagons_rotation")

# %% [markdown]
# ## Fig. 26: bridge midpoint for 0 to 7 wagons

# %%
runs = {studies.wagons_label(n): r for n, r in trains.items()}
fig = plotting.histories(runs, studies.BRIDGE, tmax=6.0)
figures.save_figure(fig, "fig26_wagons_bridge")

# %%
bridge = studies.wagon_table(trains)
bridge

# %%
fig = plotting.wagon_bars(bridge)
figures.save_figure(fig, "fig26_wagons_bridge_peaks")

# %% [markdown]
# The largest deflection during the passage cannot fall when a wagon is added (it is the same
# run up to the moment the extra wagon arrives, and the bridge peaks within the first
# three cars). What depends strongly on the number of wagons is the vibration the train leaves
# behind: after the last axle has left the bridge, the midpoint swings least with **3 and
# 7 wagons** (4 and 8 cars), as the paper finds.
#
# ## Why 4 and 8 cars: the train as a periodic load
#
# The cars load the bridge one after another, every $T = s / v$ (car-centre spacing $s$ over
# speed $v$), a loading frequency $f_v = v / s$. After the train has left, mode 1 rings with
# the sum of one contribution per car, each delayed by $T$. $N$ equal contributions of
# frequency $f_1$ cancel when the train takes a whole number of bridge periods,
# $N f_1 T = k$, i.e. for $N = k\, f_v / f_1$ cars:

# %%
studies.loading_frequencies(train.scenario).T

# %% [markdown]
# $f_v$ = 3.31 Hz and $f_1$ = 0.90 Hz (right beam), so $N$ = 3.7 and 7.3 cars: the nearest
# whole trains are 4 and 7-8 cars, where the residual vibration is smallest (3 and 7
# wagons). The same ratio explains the cars' bounce in Fig. 24: the phase of the bridge's
# swing when a car arrives advances by $f_1 T$ = 0.27 of a period per car.

# %% [markdown]
# ## Interactive: number of cars
#
# Move the `cars` slider (1 = the motor car alone, 8 = motor car and seven wagons): the
# car-body bounce of every car and the right bridge midpoint.
#
# The panel needs a running kernel: a passage is computed when you release the slider (and
# cached). The text under the slider prints the case, the overrides and the peaks of the run,
# so any setting can be re-run with `tt.simulate(tt.load_case(case, overrides))`. The static
# figure below the panel is the same plotting function at the panel's starting setting.

# %%
panel = widgets.Panel(
    "paper",
    [widgets.slider("cars", 5, 1, 8, 1, description="cars", integer=True)],
    draw=plotting.train_panel,
    peaks=["car0.bounce", "bridge.right.mid"],
    base={"dt": studies.panel_dt([{"cars": 8}])},
)
panel

# %%
fig = panel.snapshot()
figures.save_figure(fig, "fig24_wagons_panel")

# %% [markdown]
# ## Paper vs ours
#
# Every number the paper's text quotes for this study (`ttbis_core.paper.QUOTED`), ours next to
# it and the difference in percent. Our bridge and vehicle parameters are partly published and
# partly reconstructed (the paper's Tables 1, 3 and 4 are missing; see `data/*.toml`), and no
# constant was tuned to meet the paper's numbers.

# %%
notebook.table(studies.wagons_versus_paper(train, bridge), digits=3)

# %% [markdown]
# **Why they differ.** The motor car's bounce (0.029 m) and the times of the cars' maxima
# (within 0.1 s; the car spacing and the speed fix them) agree with the paper's. The wagons'
# bounces follow the paper's pattern (wagon 1 largest, wagon 3 smallest) but are larger,
# by 16-87 %: how much a wagon sinks depends on the phase and amplitude of the bridge's swing
# when it arrives, which the reconstructed girder (its mass and damping are not in the paper)
# and the published car data set. The numbers of wagons with the smallest bridge response
# (3 and 7) agree; ours is the vibration left after the train, which is what varies with the
# number of wagons.
#
# ## What we learned
#
# - The cars' responses differ although the cars are identical: each meets the bridge in a
#   different phase of its swing; the car-centre spacing and the speed set that phase.
# - The train is a periodic load of frequency $v/s$ = 3.31 Hz; when a whole number of bridge
#   periods fits in the train's passage (3.7 and 7.3 cars at 300 km/h on this bridge), the
#   cars' contributions to the free vibration cancel: hence the minima at 3 and 7 wagons.
# - The largest deflection during the passage is set by the first three cars; more wagons do
#   not increase it at this speed.
