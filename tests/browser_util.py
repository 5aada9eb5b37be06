"""Machinery of the browser test of the notebooks (``test_browser.py``).

* :class:`JupyterLabServer` runs ``python -m jupyter lab`` on a free loopback port, with a
  token and configuration, data and runtime directories of its own, on a temporary copy of
  the notebooks, and stops it and its kernels on exit, also after a failure;
* :func:`chromium_context` starts Debian's Chromium headless with a fresh profile and aborts
  every request that does not go to the loopback server;
* :class:`NotebookSession` drives one notebook: open, run all cells, read errors, read a
  panel, drag a slider with the mouse and wait for the redraw.

The panel contract (see ``ttbis_core.widgets``): a panel is an ipywidgets box with the CSS
class ``ttbis-panel``; the slider for the override ``a.b`` has the class
``ttbis-slider-a-b``; the figure is a PNG ``<img>`` in an Output widget with the class
``ttbis-figure``; an HTML widget with the class ``ttbis-peaks`` prints ``name = value``
lines, among them ``redraw = <counter>``, which grows by one per finished redraw.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path
from typing import NamedTuple

LOOPBACK = "127.0.0.1"
"""The only host the server listens on and the browser may reach."""

REPO_ROOT = Path(__file__).resolve().parents[1]
"""Root of the checkout that holds this test."""

CHROMIUM = "/usr/bin/chromium"
"""Debian's Chromium; Playwright's own browser download is not used."""

CHROMIUM_ARGS = (
    *("--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking"),
    *("--disable-component-update", "--disable-sync", "--disable-quic", "--no-proxy-server"),
)
"""Command-line switches for Chromium: headless, offline, no first-run UI."""

VIEWPORT = {"width": 1400, "height": 1600}
"""Browser window size in CSS pixels; tall enough to show a whole panel."""

STDERR_MIME = "application/vnd.jupyter.stderr"
"""MIME type JupyterLab gives to rendered stderr streams and to tracebacks."""

# Environment variables kept away from the kernel: the notebooks read TTBIS_TEST to
# shrink their work under nbval, and MPLBACKEND would replace the inline backend.
_KERNEL_ENV_DROP = ("MPLBACKEND", "TTBIS_TEST")

# Entries of the checkout that are not linked into the server's root.
_ROOT_SKIP = {"test-artifacts", "__pycache__", "node_modules"}

# JupyterLab user settings: no news, no update check, no autosave (the copy
# of the notebooks is thrown away anyway) and every cell attached to the DOM.
_LAB_SETTINGS = {
    "@jupyterlab/apputils-extension/notification": {
        "fetchNews": "false",
        "checkForUpdates": False,
        "doNotDisturbMode": True,
    },
    "@jupyterlab/docmanager-extension/plugin": {"autosave": False},
    "@jupyterlab/notebook-extension/tracker": {"windowingMode": "none"},
}


def ci_is_set():
    """Tell whether ``CI`` is set to anything but empty, ``0``, ``false`` or ``no``."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def artifacts_dir():
    """Return (and create) ``$TTBIS_ARTIFACTS/browser``, or ``test-artifacts/browser``."""
    base = os.environ.get("TTBIS_ARTIFACTS")
    folder = (Path(base) if base else REPO_ROOT / "test-artifacts") / "browser"
    folder.mkdir(parents=True, exist_ok=True)
    return folder.resolve()


def free_port():
    """Return a TCP port on loopback that the operating system found free a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind((LOOPBACK, 0))
        return sock.getsockname()[1]


def slider_class(name):
    """Return the CSS class of the slider for an override name (``track.kp``...)."""
    return "ttbis-slider-" + name.replace(".", "-").replace("_", "-")


def _processes_with_marker(name, value):
    """List the ids of the processes whose environment holds ``name=value`` (from ``/proc``)."""
    wanted = f"{name}={value}".encode()
    found = []
    for entry in Path("/proc").glob("[0-9]*"):
        if int(entry.name) == os.getpid():
            continue
        try:
            if wanted in (entry / "environ").read_bytes().split(b"\0"):
                found.append(int(entry.name))
        except OSError:
            continue
    return found


def _populate_root(notebooks, root):
    """Fill the empty folder ``root`` and return the copy of ``notebooks`` in it.

    The notebooks are copied (JupyterLab writes checkpoints and outputs into
    what it serves); the other entries of their parent folder (the package,
    data, cases) are linked, so relative paths such as ``../data`` still work.
    """
    target = root / notebooks.name
    shutil.copytree(
        notebooks, target, ignore=shutil.ignore_patterns(".ipynb_checkpoints", "__pycache__")
    )
    for entry in sorted(notebooks.parent.iterdir()):
        if entry.name == notebooks.name or entry.name.startswith(".") or entry.name in _ROOT_SKIP:
            continue
        (root / entry.name).symlink_to(entry, target_is_directory=entry.is_dir())
    return target


def _write_lab_settings(settings_dir):
    """Write the JupyterLab user settings used by the test into ``settings_dir``."""
    for plugin, values in _LAB_SETTINGS.items():
        package, name = plugin.rsplit("/", 1)
        path = settings_dir / package / f"{name}.jupyterlab-settings"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(values, indent=2))


class JupyterLabServer:
    """A private JupyterLab server on a loopback port, used as a context manager.

    Parameters
    ----------
    notebooks : path-like
        Folder holding the notebooks; a copy of it is served. The root of the
        checkout goes first on the kernel's ``PYTHONPATH``, so the kernel
        imports the same ``ttbis_core`` as the test.
    startup_timeout : float, optional
        Seconds to wait for ``/api/status`` to answer.

    Attributes
    ----------
    port : int
        Port the server listens on.
    token : str
        Token of this server only.
    notebooks_url_path : str
        Path of the copied notebooks folder relative to the server root.
    """

    def __init__(self, notebooks, startup_timeout=60.0):
        self.notebooks = Path(notebooks).resolve()
        self.startup_timeout = startup_timeout
        self.port = None
        self.token = secrets.token_hex(16)
        self.notebooks_url_path = self.notebooks.name
        self._tmp = self._log = self._proc = None
        self._marker = ("TTBIS_BROWSER_RUN", secrets.token_hex(8))
        # A proxy configured in the environment must not see loopback requests.
        self._opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))

    def __enter__(self):
        try:
            self.start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *exc_info):
        self.stop()

    @property
    def base_url(self):
        """str: ``http://127.0.0.1:<port>/``."""
        return f"http://{LOOPBACK}:{self.port}/"

    @property
    def _base(self):
        """pathlib.Path: the temporary folder of this server."""
        return Path(self._tmp.name)

    def command(self, root):
        """Return the command line (a list for :class:`subprocess.Popen`) serving ``root``."""
        lab = self._base / "config" / "lab"
        # Containers often run as root; JupyterLab refuses that unless told.
        allow_root = ["--allow-root"] if hasattr(os, "geteuid") and os.geteuid() == 0 else []
        return [
            *(sys.executable, "-m", "jupyter", "lab", "--no-browser"),
            *("--ServerApp.open_browser=False", f"--ServerApp.ip={LOOPBACK}"),
            *(f"--ServerApp.port={self.port}", "--ServerApp.port_retries=0"),
            *(f"--IdentityProvider.token={self.token}", f"--ServerApp.root_dir={root}"),
            *("--ServerApp.terminals_enabled=False", "--LabApp.news_url=None"),
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
            "--LabApp.extension_manager=readonly",
            f"--LabApp.user_settings_dir={lab / 'user-settings'}",
            f"--LabApp.workspaces_dir={lab / 'workspaces'}",
            *allow_root,
        ]

    def environment(self):
        """Return the environment of the server and its kernels.

        It is ``os.environ`` with private Jupyter and IPython folders, the
        checkout first on ``PYTHONPATH``, saved figures sent to a temporary
        folder, a marker naming this server's processes and without the
        variables that would change how the notebooks run.
        """
        base = self._base
        env = {k: v for k, v in os.environ.items() if k not in _KERNEL_ENV_DROP}
        for name in ("config", "data", "runtime"):
            env[f"JUPYTER_{name.upper()}_DIR"] = str(base / name)
        env["IPYTHONDIR"] = str(base / "ipython")
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO_ROOT), env.get("PYTHONPATH")]))
        env["TTBIS_FIGURES"] = str(base / "figures")  # not the checkout's figures/
        env["PYTHONUNBUFFERED"] = "1"
        env[self._marker[0]] = self._marker[1]
        return env

    def start(self):
        """Copy the notebooks, start the server and wait until it answers (see ``__enter__``)."""
        self._tmp = tempfile.TemporaryDirectory(prefix="ttbis-lab-")
        root = self._base / "root"
        root.mkdir()
        self.notebooks_url_path = _populate_root(self.notebooks, root).relative_to(root).as_posix()
        for name in ("config", "data", "runtime", "ipython"):
            (self._base / name).mkdir()
        _write_lab_settings(self._base / "config" / "lab" / "user-settings")
        self.port = free_port()
        self._log = open(self._base / "server.log", "wb")  # closed in stop()
        self._proc = subprocess.Popen(
            self.command(root),
            cwd=root,
            env=self.environment(),
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        self._wait_until_up()

    def _wait_until_up(self):
        """Poll ``/api/status`` until it answers.

        Raises
        ------
        RuntimeError
            When the server exits or does not answer within the timeout; the
            message ends with the tail of the server's log.
        """
        deadline = time.monotonic() + self.startup_timeout
        while True:
            if self._proc.poll() is not None:
                code = self._proc.returncode
                raise RuntimeError(f"JupyterLab exited with code {code}:\n" + self.log_tail())
            with contextlib.suppress(OSError, urllib.error.URLError):
                if "started" in (self.api("GET", "api/status", timeout=2) or {}):
                    return
            if time.monotonic() > deadline:
                raise RuntimeError(
                    f"JupyterLab did not answer /api/status within {self.startup_timeout:.0f} s:\n"
                    + self.log_tail()
                )
            time.sleep(0.25)

    def stop(self):
        """Shut down the kernels and the server; kill what does not stop.

        Safe to call more than once and after a failed :meth:`start`.
        """
        if self._proc is not None and self._proc.poll() is None:
            with contextlib.suppress(Exception):
                self.shutdown_kernels()
            self._signal_group(signal.SIGTERM)
            try:
                self._proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self._signal_group(signal.SIGKILL)
                self._proc.wait(timeout=15)
        # Kernels run in sessions of their own; end those this server started.
        for pid in _processes_with_marker(*self._marker):
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(pid, signal.SIGKILL)
        self._proc = None
        if self._log is not None:
            self._log.close()
            self._log = None
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    def _signal_group(self, signum):
        """Send a signal to the server's process group (it runs in a session of its own)."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self._proc.pid, signum)

    def notebook_url(self, notebook):
        """Return the URL, with the token, opening ``notebook`` in a fresh workspace."""
        workspace = "ttbis-" + re.sub(r"[^A-Za-z0-9]+", "-", notebook)
        path = urllib.parse.quote(f"{self.notebooks_url_path}/{notebook}")
        return f"{self.base_url}lab/workspaces/{workspace}/tree/{path}?token={self.token}&reset"

    def api(self, method, path, timeout=10):
        """Call the REST API (``path`` such as ``api/status``); return the JSON answer or None."""
        headers = {"Authorization": f"token {self.token}"}
        request = urllib.request.Request(self.base_url + path, method=method, headers=headers)
        with self._opener.open(request, timeout=timeout) as response:
            body = response.read()
        return json.loads(body) if body else None

    def shutdown_kernels(self):
        """Shut down every kernel of this server through its REST API."""
        for kernel in self.api("GET", "api/kernels") or []:
            with contextlib.suppress(Exception):
                self.api("DELETE", f"api/kernels/{kernel['id']}", timeout=30)

    def log_tail(self, lines=40):
        """Return the last ``lines`` lines of the server's log, without the token."""
        log = self._base / "server.log" if self._tmp is not None else None
        if log is None or not log.exists():
            return "(no server log)"
        text = log.read_text(errors="replace").replace(self.token, "<token>")
        return "\n".join(text.splitlines()[-lines:])


@contextlib.contextmanager
def chromium_context(executable=CHROMIUM):
    """Start the headless browser ``executable`` with a fresh profile through Playwright.

    Every request that does not go to the loopback host (nor is a ``data:``
    or ``blob:`` URL) is aborted and its URL added to the context's
    ``ttbis_blocked`` list.

    Yields
    ------
    playwright.sync_api.BrowserContext
        The persistent context; it and the browser are closed on exit, also
        when the body raises.
    """
    from playwright.sync_api import sync_playwright

    with (
        tempfile.TemporaryDirectory(prefix="ttbis-chromium-") as profile,
        sync_playwright() as playwright,
    ):
        context = playwright.chromium.launch_persistent_context(
            profile,
            executable_path=executable,
            headless=True,
            args=list(CHROMIUM_ARGS),
            viewport=VIEWPORT,
            device_scale_factor=1,
        )
        context.ttbis_blocked = []

        def only_loopback(route):
            url = route.request.url
            if (
                url.startswith(("data:", "blob:"))
                or urllib.parse.urlsplit(url).hostname == LOOPBACK
            ):
                route.continue_()
            else:
                context.ttbis_blocked.append(url)
                route.abort()

        try:
            context.route("**/*", only_loopback)
            yield context
        finally:
            context.close()


# -- driving a notebook ---------------------------------------------------------------

_NO_KERNEL = (None, "", "No Kernel")
_PANEL = ".jp-NotebookPanel:not(.lm-mod-hidden)"
_NOTEBOOK = _PANEL + " .jp-Notebook"

_JS_NOTEBOOK_READY = """
(panelSelector) => {
  const panel = document.querySelector(panelSelector);
  const kernel = panel?.querySelector('.jp-KernelName');
  const indicator = panel?.querySelector('.jp-Notebook-ExecutionIndicator');
  return {
    cells: panel ? panel.querySelectorAll('.jp-Notebook .jp-Cell').length : 0,
    kernel: kernel && !panel.querySelector('.jp-Spinner') ? kernel.innerText.trim() : null,
    status: indicator ? indicator.getAttribute('data-status') : null,
  };
}
"""

_JS_ERRORS = """(root, mime) => [...root.querySelectorAll(
  `.jp-OutputArea-output[data-mime-type="${mime}"]`)].map(e => e.innerText)
  .filter(t => /Error|Traceback/.test(t))"""

_JS_EXECUTION_STATE = f"""
([selector, stderrMime]) => {{
  const nb = document.querySelector(selector);
  if (!nb) {{ return {{ready: false}}; }}
  const prompts = [], sources = [];
  for (const cell of nb.querySelectorAll('.jp-CodeCell')) {{
    prompts.push((cell.querySelector('.jp-InputPrompt')?.textContent || '').trim());
    sources.push((cell.querySelector('.jp-InputArea-editor .cm-content')?.textContent || ''));
  }}
  // A cell is pending while it is queued or running, or when it has not run yet.
  const pending = prompts.filter((p, i) => p.includes('*')
    || (!/\\[\\d+\\]/.test(p) && sources[i].trim() !== '')).length;
  const status = document.querySelector(
    '{_PANEL} .jp-Notebook-ExecutionIndicator')?.getAttribute('data-status');
  const idle = !status || status === 'idle';
  const running = prompts.some(p => p.includes('*'));
  const failed = ({_JS_ERRORS})(nb, stderrMime).length > 0;
  return {{ready: idle && !running && (pending === 0 || failed), status, prompts}};
}}
"""

_JS_CELL_PROBLEMS = """
([selector, stderrMime]) => {
  const problems = [];
  [...document.querySelector(selector).querySelectorAll('.jp-Cell')].forEach((cell, i) => {
    const add = (kind, text) => problems.push({cell: i, kind, text});
    for (const out of cell.querySelectorAll(
        `.jp-OutputArea-output[data-mime-type="${stderrMime}"]`)) {
      add(/Error|Traceback/.test(out.innerText) ? 'error' : 'stderr', out.innerText);
    }
    for (const out of cell.querySelectorAll('.jupyter-widgets-error-widget')) {
      add('error', 'widget failed: ' + out.innerText);
    }
    for (const out of cell.querySelectorAll('.jp-OutputArea-output')) {
      if (/^Error displaying widget/.test((out.innerText || '').trim())) {
        add('error', out.innerText);
      }
    }
  });
  return problems;
}
"""

_JS_PANEL_STATE = f"""
(panel, stderrMime) => {{
  const peaks = panel.querySelector('.ttbis-peaks');
  const img = [...panel.querySelectorAll('.ttbis-figure img')].pop() || null;
  const m = peaks ? /^\\s*redraw\\s*=\\s*(\\d+)\\s*$/m.exec(peaks.innerText) : null;
  return {{
    text: peaks ? peaks.innerText : null,
    src: img ? img.getAttribute('src') : null,
    loaded: img ? (img.complete && img.naturalWidth > 0) : false,
    redraw: m ? Number(m[1]) : null,
    errors: ({_JS_ERRORS})(panel, stderrMime),
  }};
}}
"""


class Redraw(NamedTuple):
    """What one slider drag did: seconds from the release to the new figure, panel states."""

    seconds: float
    before: dict
    after: dict


class NotebookSession:
    """One notebook opened in its own browser page.

    Parameters
    ----------
    context : playwright.sync_api.BrowserContext
        Browser context from :func:`chromium_context`.
    server : JupyterLabServer
        Running server.
    notebook : str
        File name inside the notebooks folder.
    """

    def __init__(self, context, server, notebook):
        self.context = context
        self.server = server
        self.notebook = notebook
        self.page = None
        self.console_errors = []

    def open(self, timeout=90.0):
        """Open the notebook; wait until all its cells show and its kernel is idle.

        Raises
        ------
        TimeoutError
            When the notebook or its kernel is not ready within ``timeout`` s.
        """
        path = urllib.parse.quote(f"{self.server.notebooks_url_path}/{self.notebook}")
        n_cells = len(self.server.api("GET", "api/contents/" + path)["content"]["cells"])
        self.page = self.context.new_page()
        self.page.on("console", lambda m: m.type == "error" and self.console_errors.append(m.text))
        self.page.on("pageerror", lambda exc: self.console_errors.append(str(exc)))
        self.page.goto(self.server.notebook_url(self.notebook), timeout=timeout * 1000)
        state, since = self._until(
            lambda: self.page.evaluate(_JS_NOTEBOOK_READY, _PANEL),
            lambda s: (
                s["cells"] == n_cells and s["status"] == "idle" and s["kernel"] not in _NO_KERNEL
            ),
            timeout,
        )
        if since is None:
            raise TimeoutError(
                f"{self.notebook}: not ready after {timeout:.0f} s ({state['cells']} of "
                f"{n_cells} cells shown, kernel {state['kernel']!r} {state['status']!r})"
            )

    def menu(self, menu, command, label):
        """Click the entry ``label`` (command id ``command``) of the main menu ``menu``."""
        page = self.page
        page.locator(".lm-MenuBar-item", has_text=re.compile(rf"^\s*{menu}\s*$")).click()
        items = page.locator(f'.lm-Menu-item[data-command="{command}"]')
        if items.count() == 0:
            items = page.locator(".lm-Menu-item", has_text=label)
        items.first.wait_for(state="visible", timeout=10_000)
        items.first.click()

    def close(self):
        """Close the page (the kernel is shut down with the server)."""
        if self.page is not None:
            with contextlib.suppress(Exception):
                self.page.close()
            self.page = None

    def run_all(self, timeout=300.0):
        """Clear all outputs, run all cells from the *Run* menu; return the seconds it took.

        Stored outputs are cleared first, so that stale execution counts cannot
        pass for a finished run. The run has ended when no cell is queued or
        running (or a cell failed) and the kernel is idle; a :class:`TimeoutError`
        is raised when that takes longer than ``timeout`` s.
        """
        page = self.page
        self.menu("Edit", "editmenu:clear-all", "Clear Outputs of All Cells")
        page.wait_for_function(
            """(selector) => [...document.querySelectorAll(selector + ' .jp-InputPrompt')]
                 .every(p => !/\\d/.test(p.textContent))""",
            arg=_NOTEBOOK,
            timeout=10_000,
        )
        start = time.perf_counter()
        self.menu("Run", "runmenu:run-all", "Run All Cells")
        state, finished = self._until(
            lambda: page.evaluate(_JS_EXECUTION_STATE, [_NOTEBOOK, STDERR_MIME]),
            lambda s: s["ready"],
            timeout,
        )
        if finished is None:
            raise TimeoutError(
                f"{self.notebook}: cells still queued or running after {timeout:.0f} s "
                f"(prompts {state.get('prompts')}, kernel {state.get('status')})"
            )
        return finished - start

    def log_console_text(self, limit=3000):
        """Return the last ``limit`` characters of JupyterLab's log console.

        Errors raised in widget callbacks outside an Output widget end up
        there, not in a cell; the text is a diagnostic, so a failure to read
        it returns a note instead of raising.
        """
        try:
            count = self.page.locator(".jp-LogConsoleStatusItem").first.inner_text(timeout=2000)
            if count.strip() in ("", "0"):
                return "(empty)"
            self.menu("View", "logconsole:open", "Show Log Console")
            entries = self.page.locator(".jp-LogConsolePanel .jp-OutputArea-output")
            entries.first.wait_for(state="attached", timeout=5000)
            text = "\n".join(entries.all_inner_texts()).strip()
        except Exception as exc:
            return f"(not available: {type(exc).__name__})"
        return text[-limit:] if text else "(empty)"

    def cell_problems(self):
        """Return the error and stderr outputs of all cells as ``{cell, kind, text}`` dicts.

        ``kind`` is ``error`` (a traceback, or a widget that failed to render)
        or ``stderr``.
        """
        return self.page.evaluate(_JS_CELL_PROBLEMS, [_NOTEBOOK, STDERR_MIME])

    def panel_for(self, name):
        """Locate the first panel that holds the slider for the override ``name``."""
        slider = self.page.locator(f".{slider_class(name)}")
        return self.page.locator(f"{_NOTEBOOK} .ttbis-panel").filter(has=slider).first

    def panel_state(self, panel):
        """Read a panel's printed text and figure.

        Returns
        -------
        dict
            ``text``, ``src`` (the figure's data URL), ``loaded``, ``redraw``
            (the counter, or None) and ``errors`` (outputs with a traceback).
        """
        return panel.evaluate(_JS_PANEL_STATE, STDERR_MIME)

    def wait_for_panel(self, panel, timeout=60.0):
        """Wait until a panel shows a figure and its peaks, or an error; return its state."""
        panel.wait_for(state="visible", timeout=timeout * 1000)
        ready = self._poll(panel, lambda s: s["loaded"] and "peak" in (s["text"] or ""), timeout)
        return ready or self.panel_state(panel)

    def screenshot(self, panel, path):
        """Save a PNG picture of a panel, scrolled to the top of the view, to ``path``."""
        panel.evaluate("(el) => el.scrollIntoView({block: 'start'})")
        self.page.wait_for_timeout(100)
        panel.screenshot(path=str(path))

    def drag_slider(self, panel, name, fraction=0.25, timeout=60.0):
        """Drag a slider's handle with the mouse, release it and time the redraw.

        Parameters
        ----------
        panel : playwright.sync_api.Locator
            The panel holding the slider.
        name : str
            Override name of the slider.
        fraction : float, optional
            Distance to drag, as a fraction of the slider's track (negative: left).
        timeout : float, optional
            Seconds to wait for the redraw before giving up.

        Returns
        -------
        Redraw
            Seconds from the release until a higher redraw counter and a new
            figure show (polled every 50 ms), and the panel states.

        Raises
        ------
        AssertionError
            When the panel does not redraw in time or shows an error; the
            message holds the panel's text and JupyterLab's log console.
        """
        slider = panel.locator(f".{slider_class(name)}").first
        slider.scroll_into_view_if_needed()
        handle = slider.locator(".noUi-handle").first.bounding_box()
        track = slider.locator(".noUi-base").first.bounding_box()
        x, y = handle["x"] + handle["width"] / 2, handle["y"] + handle["height"] / 2
        end = min(max(x + fraction * track["width"], track["x"]), track["x"] + track["width"])
        before = self.panel_state(panel)
        count = -1 if before["redraw"] is None else before["redraw"]
        self.page.mouse.move(x, y)
        self.page.mouse.down()
        self.page.mouse.move(end, y, steps=10)
        start = time.perf_counter()
        self.page.mouse.up()
        after = self._poll(panel, lambda s: _redrawn(s, count, before["src"]), timeout)
        seconds = time.perf_counter() - start
        if after is None or after["errors"]:
            raise AssertionError(self._no_redraw(panel, name, before, timeout))
        return Redraw(seconds, before, after)

    def _poll(self, panel, done, timeout):
        """Read a panel every 50 ms until ``done(state)`` or an error; None after ``timeout``."""
        state, since = self._until(
            lambda: self.panel_state(panel), lambda s: s["errors"] or done(s), timeout, 1, 50
        )
        return None if since is None else state

    def _until(self, probe, ready, timeout, polls=3, interval=200):
        """Call ``probe()`` every ``interval`` ms until ``ready`` holds for ``polls`` in a row.

        Several polls guard against passing moments (the kernel is idle for a
        moment between two queued cells).

        Returns
        -------
        tuple
            The last state and the time (:func:`time.perf_counter`) at which
            ``ready`` began to hold, or None for it after ``timeout`` s.
        """
        deadline, since, streak = time.perf_counter() + timeout, None, 0
        while True:
            state, now = probe(), time.perf_counter()
            if ready(state):
                since, streak = since or now, streak + 1
            else:
                since, streak = None, 0
            if streak >= polls:
                return state, since
            if now > deadline:
                return state, None
            self.page.wait_for_timeout(interval)

    def _no_redraw(self, panel, name, before, timeout):
        """Explain why dragging the slider ``name`` gave no redraw."""
        state = self.panel_state(panel)
        if state["errors"]:
            return f"{self.notebook}: dragging {name!r} raised in the panel:\n" + "\n".join(
                state["errors"]
            )
        figure = "unchanged" if state["src"] == before["src"] else "changed"
        return (
            f"{self.notebook}: dragging slider {name!r} did not redraw the panel within "
            f"{timeout:.0f} s: redraw counter {state['redraw']} (was {before['redraw']}), "
            f"figure {figure}.\nPanel text:\n{state['text']}\n"
            f"JupyterLab log console (kernel messages outside cells):\n{self.log_console_text()}"
        )


def _redrawn(state, count, src):
    """Tell whether a panel state shows a redraw counter above ``count`` and a new figure."""
    fresh = state["loaded"] and state["src"] != src
    return fresh and state["redraw"] is not None and state["redraw"] > count
