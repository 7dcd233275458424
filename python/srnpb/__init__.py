"""srnpb: simple recurrent networks with parametric bias for robot trajectories.

Simulate walks of a legged robot, train a network on them, recognise which walk is being done
from its parametric-bias (PB) units, predict the next position and generate whole walks::

    import srnpb
    walks = {name: srnpb.simulate(name, seed=0) for name in ("sine", "circle", "line")}
    model = srnpb.train(walks, config="default")
    xy = srnpb.simulate("sine2")
    rec = model.recognise(xy)                # PB adapted online, step by step
    print(rec.label, srnpb.one_step_rmse(xy, rec.prediction))   # label, RMSE (x, y), here metres
    path = model.generate(rec.pb[-1], steps=200, start=xy[:20])  # imitate it, (200, 2)

All positions are numpy float64 arrays of shape (T, 2), in the data's own units (the simulator
writes metres; every error and forecast comes back in the same units; ``train(unit=...)`` names
them). Times (``t=``, seconds or ``time_unit="ms"``) give the model its sample period, and walks
at another are resampled to it, as on the command line. Errors with the input raise
``srnpb.SrnpbError`` subclasses, which are ``ValueError``; missing files raise
``FileNotFoundError``. ``srnpb.read_bag`` reads a recording from a ROS 2 bag's topic (MCAP) as a
``Trajectory``, which every function taking positions takes (with its times), and
``srnpb.write_bag`` writes walks as one. ``srnpb.from_frame`` reads recordings from a pandas or polars table,
``srnpb.sweep`` trains and scores a grid of settings (on threads or Ray), and ``srnpb.sklearn``
holds scikit-learn estimators.
"""

from . import _srnpb
from ._srnpb import *  # noqa: F403  (the extension's names are the package's)
from ._srnpb import Trajectory
from .frames import Recordings, from_frame
from .sweep import SweepResult, one_step_score, sweep

__all__ = [*_srnpb.__all__, "Recordings", "SweepResult", "from_frame", "one_step_score", "read_csv", "sweep"]

read_csv = Trajectory.read_csv
"""Read a trajectory CSV file (``x,y`` columns, ``t`` and ``heading`` optional)."""
