"""The platform's browser front end: the book's Scene Viewer and QMotor as a web page (ch. 10).

The page is served by **viser** (nerfstudio-project/viser): a Python-side scene tree (frames,
cylinders, boxes, meshes, line segments) and GUI panels (buttons, sliders, number and text
inputs, dropdowns, folders, uPlot charts) whose callbacks run in Python, over one websocket,
with its pre-built three.js client shipped in the wheel (no Node build, nothing fetched at
run time).

**Why viser, not meshcat.** Both were tried on these machines (pip wheels, a cylinder arm, a
wireframe workspace box, headless Chromium). Both render the scene. meshcat (as Pinocchio and
Drake use it) is a scene only: its "Open Controls" panel edits scene properties, it has no
widgets that call back into Python and no charts, so the control panels, the manual-move
sliders, the teach pendant and the plots would all be a hand-written page beside it; it runs
its server as a separate ZMQ + tornado process (default ports 7000 and 6000), and pulls
in IPython. viser has per-client GUI handles (so a token typed in one browser authorises only
that browser), callbacks on every widget, uPlot for time series at hundreds of points per
redraw, a z-up scene, port 0 for tests, and runs in-process on its own thread. The price:
viser's websocket does not check the page's Origin, so any page open in the same browser can
reach a loopback server; that is why every command still carries the platform's token, checked
by the control socket, not by the page.

Layout (one concept per file):

- :mod:`.geometry`: the parts an arm is drawn with (the URDF's visuals and meshes, or solids
  from its joint frames), placed by :mod:`armcontrol.model.kinematics`; no viewer involved;
- :mod:`.scene`: those parts as viser scene-tree nodes, one per joint frame; the workspace box,
  the virtual walls, tool paths;
- :mod:`.signals`: the named signals, the buffer the plots read (the producer never waits);
- :mod:`.plots`: a uPlot chart of a signal window;
- :mod:`.replay`: a finished :class:`~armcontrol.sim.result.Result` replayed (``armcontrol ui
  RESULT.h5``);
- :mod:`.server`: the web server on loopback;
- :mod:`.command`: the ``armcontrol ui`` command.

Importing this package does not import viser; the modules that draw do, when used.
"""
