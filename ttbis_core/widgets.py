"""One slider helper and one interactive panel, used by every notebook.

Sliders never update while dragged (``continuous_update=False``): a setting is
computed when the slider is released. A panel has a compute function (what to run
for a setting: a passage, both structure models, a reference solution...) and a draw
function (how to show it, from :mod:`ttbis_core.plotting`); the panel owns the cache
of what it computed, bounded in bytes, so moving back to a setting redraws at once.
:func:`ttbis_core.clear_caches` empties every panel's cache.

The panel's HTML states the case, the overrides (as JSON), the peaks and a
redraw counter, so that a person, and the browser test, can check the figure
against a run of :func:`ttbis_core.simulate` for the same setting.
"""

from __future__ import annotations

import html
import json
import time
from collections.abc import Callable, Iterable, Mapping
from typing import TYPE_CHECKING

from .cases import load_case
from .errors import TTBISError
from .simulate import Result, ResultCache, simulate

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .params import Scenario

PANEL_BYTES = 256 * 2**20
"""Default bound of a panel's cache in bytes (a 10 s passage of the paper's case is ~6 MB)."""


def _css(name):
    return "ttbis-slider-" + name.replace(".", "-").replace("_", "-")


def slider(
    name: str,
    value: float,
    min: float,
    max: float,
    step: float,
    description: str | None = None,
    integer: bool = False,
    fmt: str | None = None,
) -> object:
    """A slider for parameter ``name`` that updates on release only.

    Parameters
    ----------
    name : str
        Override name (``speed``, ``bridge.length``, ``track.kp`` ...).
    value, min, max, step : float
        Initial value and range.
    description : str, optional
        Label shown next to the slider (default: the name).
    integer : bool
        An IntSlider instead of a FloatSlider.
    fmt : str, optional
        Readout format, e.g. ``".3g"``.

    Returns
    -------
    ipywidgets.FloatSlider or ipywidgets.IntSlider
        With the CSS class ``ttbis-slider-<name>`` and the attribute ``ttbis_name``.
    """
    import ipywidgets as w

    cls = w.IntSlider if integer else w.FloatSlider
    kwargs = {"readout_format": fmt} if fmt else {}
    s = cls(
        value=value,
        min=min,
        max=max,
        step=step,
        description=description or name,
        continuous_update=False,
        style={"description_width": "initial"},
        layout=w.Layout(width="420px"),
        **kwargs,
    )
    s.add_class(_css(name))
    s.ttbis_name = name
    return s


def main_result(data: object, scenario: Scenario | None = None) -> Result | None:
    """The run of ``scenario`` among what a panel computed, whose peaks it prints.

    Parameters
    ----------
    data : object
        What the compute function returned: a :class:`~ttbis_core.Result`, or a
        mapping of runs (``{label: Result or DataFrame}``).
    scenario : Scenario, optional
        The panel's setting.

    Returns
    -------
    Result or None
        ``data`` itself when it is a Result; else the first Result in ``data`` whose
        scenario is ``scenario``, else the first Result in it; None without any.
    """
    if isinstance(data, Result):
        return data
    if not isinstance(data, Mapping):
        return None
    results = [r for r in data.values() if isinstance(r, Result)]
    for r in results:
        if scenario is not None and r.scenario == scenario:
            return r
    return results[0] if results else None


class Panel:
    """Sliders, a figure and the peaks of one setting, recomputed and redrawn on release.

    Parameters
    ----------
    case : str
        Case name for :func:`ttbis_core.load_case`.
    sliders : iterable
        Widgets from :func:`slider`.
    compute : callable, optional
        ``compute(scenario) -> data``: what the setting needs, e.g.
        :func:`ttbis_core.simulate` (the default) or
        :func:`ttbis_core.studies.track_pair`. Called once per setting; the panel
        caches the data.
    draw : callable
        ``draw(data) -> matplotlib Figure``, e.g. a function of
        :mod:`ttbis_core.plotting`; never simulates.
    peaks : iterable of str
        Output columns whose peaks are printed (of :func:`main_result` of the data).
    base : dict, optional
        Fixed overrides applied before the sliders'.
    transforms : dict, optional
        ``{slider name: f(value) -> {override: value}}`` for sliders that show
        a factor or a unit other than the parameter's own (e.g. km/h).
    max_bytes : int
        Bound of the panel's cache (estimated from the results' frames).

    Attributes
    ----------
    case : str
        Case name.
    sliders : list
        The sliders.
    compute : callable
        ``compute(scenario) -> data``.
    draw : callable
        ``draw(data) -> Figure``.
    peak_names : list of str
        The outputs whose peaks are printed.
    base : dict
        Fixed overrides.
    transforms : dict
        Slider transforms.
    cache : ResultCache
        What the panel computed, by scenario.
    redraws : int
        Finished redraws.
    text : ipywidgets.HTML
        The printed lines (CSS class ``ttbis-peaks``).
    figure : ipywidgets.Output
        The figure (CSS class ``ttbis-figure``).
    widget : ipywidgets.VBox
        The whole panel (CSS class ``ttbis-panel``).
    """

    def __init__(
        self,
        case: str,
        sliders: Iterable,
        compute: Callable[[Scenario], object] | None = None,
        draw: Callable[[object], Figure] | None = None,
        peaks: Iterable[str] = (),
        base: Mapping | None = None,
        transforms: Mapping[str, Callable] | None = None,
        max_bytes: int = PANEL_BYTES,
    ) -> None:
        import ipywidgets as w

        if draw is None:
            raise TypeError("Panel needs a draw function: draw(data) -> Figure")
        self.case = case
        self.sliders = list(sliders)
        self.compute = compute or simulate
        self.draw = draw
        self.peak_names = list(peaks)
        self.base = dict(base or {})
        self.transforms = dict(transforms or {})
        self.cache = ResultCache(max_bytes, name=f"panel {case}")
        self.redraws = 0
        self.text = w.HTML()
        self.text.add_class("ttbis-peaks")
        self.figure = w.Output()
        self.figure.add_class("ttbis-figure")
        self.widget = w.VBox([w.VBox(self.sliders), self.text, self.figure])
        self.widget.add_class("ttbis-panel")
        for s in self.sliders:
            s.observe(self._on_change, names="value")
        self.redraw()

    def overrides(self) -> dict:
        """The overrides of the current slider setting.

        Returns
        -------
        dict
            The base overrides, then each slider's (through its transform).
        """
        out = dict(self.base)
        for s in self.sliders:
            f = self.transforms.get(s.ttbis_name)
            out.update(f(s.value) if f else {s.ttbis_name: s.value})
        return out

    def scenario(self) -> Scenario:
        """The scenario of the current slider setting.

        Returns
        -------
        Scenario
            ``load_case(case, overrides())``.
        """
        return load_case(self.case, self.overrides())

    def data(self, scenario: Scenario | None = None) -> object:
        """What the compute function gives for a setting, from the panel's cache.

        Parameters
        ----------
        scenario : Scenario, optional
            The setting (default: the sliders').

        Returns
        -------
        object
            ``compute(scenario)``, computed once per setting.
        """
        scenario = self.scenario() if scenario is None else scenario
        return self.cache.get(scenario, lambda: self.compute(scenario))

    def snapshot(self) -> Figure:
        """The panel's figure at its current setting, without a widget (for saving).

        Returns
        -------
        matplotlib.figure.Figure
        """
        return self.draw(self.data())

    def _on_change(self, change):
        self.redraw()

    def redraw(self) -> None:
        """Compute (or fetch) the data of the current setting and redraw.

        Drawing happens inside the figure's Output widget, so an error in a
        callback shows in the panel; a user error (an unstable ``dt``, a bad
        value) is printed in the panel's text instead of a figure.
        """
        start = time.perf_counter()
        ov = self.overrides()
        lines = [f"case = {self.case}", f"overrides = {json.dumps(ov, sort_keys=True)}"]
        lines += [f"{s.ttbis_name} = {s.value:.6g}" for s in self.sliders]
        with self.figure:
            try:
                scenario = load_case(self.case, ov)
                data = self.data(scenario)
            except TTBISError as exc:
                self.figure.clear_output()
                self._show(lines + [f"error = {exc}"])
                return
            self._draw(data)
        self.redraws += 1
        result = main_result(data, scenario)
        if result is not None:
            peaks = result.peaks()
            lines += [f"peak {n} = {peaks[n]:.6e}" for n in self.peak_names]
        lines += [f"elapsed = {time.perf_counter() - start:.3f} s", f"redraw = {self.redraws}"]
        self._show(lines)

    def _draw(self, data):
        import matplotlib.pyplot as plt
        from IPython.display import display

        fig = self.draw(data)
        self.figure.clear_output(wait=True)
        display(fig)
        plt.close(fig)

    def _show(self, lines):
        self.text.value = "<pre>" + html.escape("\n".join(lines)) + "</pre>"

    def _ipython_display_(self):
        from IPython.display import display

        display(self.widget)
